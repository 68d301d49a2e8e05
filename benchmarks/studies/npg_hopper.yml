# NPG with and without rllab's step rule (reject a step that does not improve the surrogate or exceeds the KL
# bound) against sb3-contrib's TRPO with rl-zoo3's settings.
title: NPG (with and without step rejection) against TRPO on Hopper-v5
variants:
  npg: {algo: npg}
  npg_reject: {algo: npg, hyperparams: hyperparams/npg.yml, overrides: {reject_bad_steps: "True"}}
  trpo: {algo: trpo, hyperparams: benchmarks/conf/trpo.yml}
envs: [Hopper-v5]
seeds: [0, 1, 2]
budget: 500000
evaluation: {freq: 10000, episodes: 5}
reference: trpo
thresholds: {Hopper-v5: 2500}
references:
  zoo:
    source: "rl-zoo3's benchmark table (benchmark.md; Hopper-v3, one agent evaluated)"
    scores: {Hopper-v5: {trpo: [3618, 357, 1000000]}}
  tianshou:
    source: "Tianshou's MuJoCo benchmark (Hopper-v3, 10 seeds)"
    scores: {Hopper-v5: {trpo: [2046, 1038, 1000000], npg: [1915, 551, 1000000]}}
