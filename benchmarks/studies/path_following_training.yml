# The path-following robot's learners: DDPG (the path-following talk's learner), PPO and PPG with their bundled
# entries on both environments. After each run its final model drives 100 held-out paths (after_run); the
# classical controllers drive the same paths once:
#   python benchmarks/path_following.py controllers --study path_following_training
title: Path following, learned agents (training curves)
variants:
  ddpg: {algo: ddpg}
  ppo: {algo: ppo}
  ppg: {algo: ppg}
envs: [PathFollowing-v0, PathFollowingPID-v0]
seeds: [0, 1, 2]
evaluation: {freq: 10000, episodes: 5}
reference: ddpg
after_run: {script: path_following.py, args: [evaluate-run]}
report:
  - comparison
  - {script: path_following.py, args: [report, --name, path_following_training]}
