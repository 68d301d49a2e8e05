# The path-following robot's learners: DDPG (the path-following talk's learner), PPO and PPG with their bundled
# entries on both environments. This study's report holds the training curves; the evaluation on 100 fixed
# held-out paths against the classical controllers needs the trained models, so it is a separate script:
#   python benchmarks/path_following.py --logs benchmarks/logs/path_following_training --out benchmarks/results
title: Path following, learned agents (training curves)
variants:
  ddpg: {algo: ddpg}
  ppo: {algo: ppo}
  ppg: {algo: ppg}
envs: [PathFollowing-v0, PathFollowingPID-v0]
seeds: [0, 1, 2]
evaluation: {freq: 10000, episodes: 5}
reference: ddpg
