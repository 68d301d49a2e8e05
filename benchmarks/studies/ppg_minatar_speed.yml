# What PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) costs per environment step against SB3's PPO at the
# same rollout settings on MinAtar Breakout-v1 (Young and Tian 2019): every PPG variant reads PPO's bundled MinAtar
# entry (the same envs, rollout, minibatches, epochs, optimiser and network) and changes only PPG's own keys.
#   ppg_as_ppo: PPG's code doing PPO's updates (SB3's layout, one clipping group, E_V = E_pi, no auxiliary phase);
#               it learns exactly as PPO does, so its ratio is the implementation's overhead alone.
#   ppg_aux:    the same layout with the paper's auxiliary phase (N_pi 32, E_aux 6).
#   ppg_dual:   the paper's separate policy and value networks (two CNNs at every step) and its auxiliary phase.
title: PPG's cost per step against PPO at the same rollout settings on MinAtar Breakout-v1
variants:
  ppo: {algo: ppo}
  ppg_as_ppo:
    algo: ppg
    hyperparams: hyperparams/ppo.yml
    overrides: {arch: "'shared_extractor'", clip_per_network: "False", n_value_epochs: 5, n_aux_epochs: 0}
  ppg_aux:
    algo: ppg
    hyperparams: hyperparams/ppo.yml
    overrides: {arch: "'shared_extractor'", clip_per_network: "False", n_value_epochs: 5, n_policy_iterations: 32,
                n_aux_epochs: 6}
  ppg_dual:
    algo: ppg
    hyperparams: hyperparams/ppo.yml
    overrides: {arch: "'dual'", n_value_epochs: 5, n_policy_iterations: 32, n_aux_epochs: 6}
envs: [MinAtar/Breakout-v1]
seeds: [0, 1, 2]
budget: 300000
evaluation: {freq: 100000, episodes: 10}
reference: ppo
random_scores: {MinAtar/Breakout-v1: 0.4}  # benchmarks/random_scores.py, 100 episodes
