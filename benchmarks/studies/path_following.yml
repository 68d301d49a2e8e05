# Learned PID gains on the path-following robot, posed as residuals: the action multiplies each hand-tuned gain by
# up to 2 or 1/2 (action 0 = the fixed gains), the observation adds the curvature ahead and the error's rate, and
# the reward is the reported metric as a cost (cross-track error plus turning effort). SB3's SAC, TD3 and DDPG (the
# path-following talk's learner), on the nominal kinematic robot and under the realistic disturbance preset.
# After each run, its final model drives the 100 held-out paths (reset seeds 100000-100099); the classical
# controllers drive the same paths once per condition:
#   python benchmarks/path_following.py controllers --study path_following
title: Path following, learned residual gains against the fixed tuned gains
variants:
  sac: {algo: sac, hyperparams: benchmarks/conf/path_following/sac.yml,
        overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking'}"}}
  td3: {algo: td3, hyperparams: benchmarks/conf/path_following/td3.yml,
        overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking'}"}}
  ddpg: {algo: ddpg,
         overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking'}"}}
  sac_realistic: {algo: sac, hyperparams: benchmarks/conf/path_following/sac.yml,
                  overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
  td3_realistic: {algo: td3, hyperparams: benchmarks/conf/path_following/td3.yml,
                  overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
  ddpg_realistic: {algo: ddpg,
                   overrides: {env_kwargs: "{'action_mode':'residual','observation':'full','reward':'tracking','disturbances':'realistic'}"}}
envs: [PathFollowingPID-v0]
seeds: [0, 1, 2]
budget: 30000
evaluation: {freq: 5000, episodes: 5}
reference: ddpg
after_run: {script: path_following.py, args: [evaluate-run]}
report:
  - comparison
  - {script: path_following.py, args: [report, --name, path_following]}
