"""Mobile-robot path-following environments and classical controllers.

Importing this package registers with gymnasium:

* ``PathFollowing-v0`` -> :class:`PathFollowingEnv` (action: forward speed and turn rate);
* ``PathFollowingPID-v0`` -> :class:`PathFollowingPIDEnv` (action: K_p, K_i, K_d, ε of a feedback-linearised PID);
* ``PathFollowingMujoco-v0`` -> :class:`PathFollowingEnv` with ``robot="mujoco"`` (a physics robot; needs ``mujoco``;
  ``PathFollowingPID-v0`` takes ``robot="mujoco"`` too);
* when the ``minatar`` package is installed, MinAtar's games as ``MinAtar/<Game>-v0`` and ``-v1`` (see
  :mod:`sb3_pgx.envs.minatar`).
"""

from gymnasium.envs.registration import register, registry

from sb3_pgx.envs.controllers import (
    FeedbackLinearizedPIDController,
    FixedGainsPolicy,
    PurePursuitController,
)
from sb3_pgx.envs.disturbances import PRESETS as DISTURBANCE_PRESETS
from sb3_pgx.envs.disturbances import Disturbances, DriveTrain
from sb3_pgx.envs.evaluation import EpisodeResult, plot_trajectories, run_episode, summarize
from sb3_pgx.envs.kinematics import UnicycleLimits, to_robot_frame, to_world_frame, unicycle_step, wrap_angle
from sb3_pgx.envs.minatar import minatar_env_ids, register_minatar_envs
from sb3_pgx.envs.obstacles import Obstacles
from sb3_pgx.envs.path_following import RICH_SCALARS, PathFollowingEnv, PathFollowingPIDEnv
from sb3_pgx.envs.paths import Path, Projection, random_path
from sb3_pgx.envs.pid import HAND_TUNED_GAINS, GainRanges, PIDGains, ResidualGains
from sb3_pgx.envs.rewards import RewardTerms, RewardWeights, reward_terms

ENV_IDS = {
    "PathFollowing-v0": "sb3_pgx.envs.path_following:PathFollowingEnv",
    "PathFollowingPID-v0": "sb3_pgx.envs.path_following:PathFollowingPIDEnv",
    "PathFollowingMujoco-v0": "sb3_pgx.envs.path_following:PathFollowingEnv",
}

ENV_KWARGS = {"PathFollowingMujoco-v0": {"robot": "mujoco"}}

for _env_id, _entry_point in ENV_IDS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point, kwargs=ENV_KWARGS.get(_env_id, {}))

register_minatar_envs()  # MinAtar/<Game>-v0 and -v1, when the minatar package is installed

__all__ = [
    "DISTURBANCE_PRESETS",
    "ENV_IDS",
    "HAND_TUNED_GAINS",
    "RICH_SCALARS",
    "Disturbances",
    "DriveTrain",
    "EpisodeResult",
    "FeedbackLinearizedPIDController",
    "FixedGainsPolicy",
    "GainRanges",
    "Obstacles",
    "PIDGains",
    "Path",
    "PathFollowingEnv",
    "PathFollowingPIDEnv",
    "Projection",
    "PurePursuitController",
    "ResidualGains",
    "RewardTerms",
    "RewardWeights",
    "UnicycleLimits",
    "minatar_env_ids",
    "plot_trajectories",
    "random_path",
    "register_minatar_envs",
    "reward_terms",
    "run_episode",
    "summarize",
    "to_robot_frame",
    "to_world_frame",
    "unicycle_step",
    "wrap_angle",
]
