# PPO and PPG (Cobbe et al., "Phasic Policy Gradient", ICML 2021) tuned for MinAtar (Young and Tian, "MinAtar: An
# Atari-Inspired Testbed for Thorough and Reproducible Reinforcement Learning Experiments", 2019) at equal trial
# budgets, over their bundled entries (MinAtar's baseline network, which the sampled net_arch and activation refine).
# PPG's search space is rl-zoo3's PPO space plus its phase keys and its network layout (arch). Tuned on Breakout
# only, so that the entries it gives can be used on every game. The minibatch is drawn from 32 to 1024 samples
# (batch_size_pow 5-10, the range rl-zoo3's PPO sampler describes; it draws from 4 samples, 2^2): at 4 samples and 20
# epochs, PPO trained at 55 steps per second on one core (measured once, not recorded), against 4,000 at the bundled
# entry's 256 samples and 4 epochs, so one such trial of 500k steps would take about 2.5 hours.
#
# ppg_capped searches PPG's space with its cost per step bounded: at most 5 policy epochs (the PPO trials' best had 5),
# 4 value epochs and 6 auxiliary epochs (the paper's E_aux), minibatches of at least 128 samples and auxiliary
# minibatches of at least 256. In the unbounded space the best PPG trials ran 20 policy epochs on minibatches of 32 to
# 256 samples and took 14 to 23 times as long as PPO's best trial (2,066 and 3,281 s against 145 s for 500k steps): a
# 3M-step run of such an entry would take about 3.4 hours on one core (six of its trials). ppg_capped's best trial
# (trial 18) gives the bundled PPG entries.
title: PPO and PPG on MinAtar Breakout-v1 at equal trial budgets
variants:
  ppo: {algo: ppo}
  ppg: {algo: ppg}
  ppg_capped:
    algo: ppg
    bounds: {n_epochs: "1,5", n_value_epochs: "1,2,4", n_aux_epochs: "2,4,6", batch_size_pow: "7:10",
             aux_batch_size_pow: "8:11"}
envs: [MinAtar/Breakout-v1]
trials: 20
budget: 500000
evaluations: 5
eval_episodes: 10
sampler: tpe
pruner: median
workers: 2
heartbeat: 60
bounds:
  batch_size_pow: "5:10"
