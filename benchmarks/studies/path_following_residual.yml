# Residual reinforcement learning (Johannink et al., "Residual Reinforcement Learning for Robot Control", ICRA 2019;
# Silver et al., "Residual Policy Learning", 2018) where a classical controller has the most to lose: under the
# realistic disturbance preset on the kinematic robot, and on the MuJoCo robot. SAC and TD3 correct the
# feedback-linearised PID's (u, omega) command (PathFollowing-v0, PathFollowingMujoco-v0) or choose residual gains
# (PathFollowingPID-v0 on the MuJoCo robot); the full observation and the tracking reward throughout. After each
# run its final model drives the 100 held-out paths; the classical controllers drive the same paths per condition:
#   python benchmarks/path_following.py controllers --study path_following_residual
title: Path following, residual agents under disturbances and on the MuJoCo robot
variants:
  sac_uw_realistic: {algo: sac, hyperparams: benchmarks/conf/path_following/sac.yml, envs: [PathFollowing-v0],
                     overrides: {env_kwargs: "{'action_mode':'residual','base_controller':'pid','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
  td3_uw_realistic: {algo: td3, hyperparams: benchmarks/conf/path_following/td3.yml, envs: [PathFollowing-v0],
                     overrides: {env_kwargs: "{'action_mode':'residual','base_controller':'pid','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
  sac_uw_mujoco: {algo: sac, hyperparams: benchmarks/conf/path_following/sac.yml, envs: [PathFollowingMujoco-v0],
                  overrides: {env_kwargs: "{'action_mode':'residual','base_controller':'pid','observation':'full','reward':'tracking'}"}}
  td3_uw_mujoco: {algo: td3, hyperparams: benchmarks/conf/path_following/td3.yml, envs: [PathFollowingMujoco-v0],
                  overrides: {env_kwargs: "{'action_mode':'residual','base_controller':'pid','observation':'full','reward':'tracking'}"}}
  sac_gains_mujoco: {algo: sac, hyperparams: benchmarks/conf/path_following/sac.yml, envs: [PathFollowingPID-v0],
                     overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','robot':'mujoco'}"}}
  td3_gains_mujoco: {algo: td3, hyperparams: benchmarks/conf/path_following/td3.yml, envs: [PathFollowingPID-v0],
                     overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','robot':'mujoco'}"}}
envs: [PathFollowing-v0, PathFollowingMujoco-v0, PathFollowingPID-v0]
seeds: [0, 1, 2]
budget: 30000
evaluation: {freq: 5000, episodes: 5}
after_run: {script: path_following.py, args: [evaluate-run]}
report:
  - comparison
  - {script: path_following.py, args: [report, --name, path_following_residual]}
