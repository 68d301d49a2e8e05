# The learners of the path-following benchmark tuned at equal trial budgets on the learning problem where learned
# gains have the most to gain: residual gains on PathFollowingPID-v0 under the realistic disturbance preset (the
# full observation, the tracking reward). SB3's SAC, TD3 and DDPG (the path-following talk's learner) over the
# benchmark's entries; the trial's value is the mean tracking return of its last evaluation.
title: SAC, TD3 and DDPG on residual gains under realistic disturbances at equal trial budgets
variants:
  sac: {algo: sac, hyperparams: benchmarks/conf/path_following/sac.yml,
        overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
  td3: {algo: td3, hyperparams: benchmarks/conf/path_following/td3.yml,
        overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
  ddpg: {algo: ddpg,
         overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
envs: [PathFollowingPID-v0]
trials: 16
budget: 20000
evaluations: 4
eval_episodes: 10
sampler: tpe
pruner: median
workers: 2
heartbeat: 60
