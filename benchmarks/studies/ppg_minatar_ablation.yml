# What PPG's gain on MinAtar Breakout-v1 comes from, around its bundled entry (one network, the value head on its
# detached output): the network layout (separate policy and value networks; one network whose value head trains the
# trunk too) and the auxiliary phase itself (n_aux_epochs 0: PPG's code without it, PPO's updates on the same network
# except that the value head does not train the trunk). The entry's own runs, and PPO's with its bundled entry for
# scale, are those of the study `ppg_minatar`.
title: PPG ablation on MinAtar Breakout-v1 (network layout, auxiliary phase)
variants:
  ppg: {runs_from: ppg_minatar}  # the comparison's PPG runs, trained once for both studies
  ppg_dual: {algo: ppg, overrides: {arch: "'dual'"}}
  ppg_shared: {algo: ppg, overrides: {arch: "'shared'"}}
  ppg_no_aux: {algo: ppg, overrides: {n_aux_epochs: 0}}
  ppo: {runs_from: ppg_minatar}  # PPO with its bundled entry, for scale
envs: [MinAtar/Breakout-v1]
seeds: [0, 1, 2]
budget: 3000000
evaluation: {freq: 100000, episodes: 10}
reference: ppg
random_scores: {MinAtar/Breakout-v1: 0.4}  # benchmarks/random_scores.py, 100 episodes
