# PPG on LunarLander-v3, one seed per variant, around the bundled entry (hyperparams/ppg.yml): one gradient-clipping
# norm over both networks as before the fidelity fixes (the reference here), no clipping, the shared and detached
# architectures, the auxiliary Adam's eps of the reference code (1e-8), advantages normalised per rollout, larger
# policy-phase minibatches. The runs were made as separate grids (their runner commands name them) and are recorded
# together; the bundled entry itself is in the ppg_lunarlander study. One seed cannot separate differences of the
# size of the seed spread.
title: PPG ablations on LunarLander-v3, one seed
variants:
  ppg_joint: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {clip_per_network: "False"}}
  ppg_noclip: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {max_grad_norm: "None"}}
  ppg_shared: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {arch: "'shared'"}}
  ppg_detach: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {arch: "'detach'"}}
  ppg_aux_eps8: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {aux_optimizer_kwargs: "dict(eps=1e-8)"}}
  ppg_adv_rollout: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {advantage_normalization: "'rollout'"}}
  ppg_b512: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {batch_size: 512}}
  ppg_b2048: {algo: ppg, hyperparams: hyperparams/ppg.yml, overrides: {batch_size: 2048}}
envs: [LunarLander-v3]
seeds: [0]
budget: 1000000
evaluation: {freq: 25000, episodes: 10}
reference: ppg_joint
thresholds: {LunarLander-v3: 200}
