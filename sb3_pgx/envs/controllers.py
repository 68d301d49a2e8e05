"""Classical path-following controllers usable wherever an SB3 model is (``predict`` -> ``(action, state)``).

* :class:`PurePursuitController` (``PathFollowing-v0``, either observation): steers along the circular arc through
  the point to follow, i.e. the first two observation entries.
* :class:`FeedbackLinearizedPIDController` (``PathFollowing-v0`` with ``observation="rich"``): the PID of
  :mod:`sb3_pgx.envs.pid` with fixed gains (:meth:`Controller.for_env` gives it the ones tuned for the env's robot,
  ``env.unwrapped.tuned_gains``). It needs the robot's heading error and signed offset from
  the path, which the observation of Micko, Lee and Suen's path-following talk, (x_r, y_r), does not carry, so it
  reads them from the last four entries of the rich observation; it raises ``ValueError`` on that 2-dimensional
  observation. The holonomic point's
  error is taken as offset + ε·sin(heading error), exact on straight stretches. Its PID memory (∫e and the
  previous e, per env) travels in the ``state`` that ``predict`` returns, like an SB3 recurrent policy, so
  ``evaluate_policy`` resets it at episode starts.
* :class:`FixedGainsPolicy` (``PathFollowingPID-v0``): always chooses the same coefficients (through
  :meth:`Controller.for_env`, the ones tuned for the env's robot: :data:`~sb3_pgx.envs.pid.HAND_TUNED_GAINS` for the
  kinematic robot, :data:`~sb3_pgx.envs.pid.MUJOCO_TUNED_GAINS` for the MuJoCo one).

Observations may be single (``(d,)``) or batched (``(n, d)``); actions come back with the same batch shape.
"""

from __future__ import annotations

from typing import Any, ClassVar, TypeVar

import gymnasium as gym
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sb3_pgx.common.checks import check_non_negative, check_positive
from sb3_pgx.envs.kinematics import UnicycleLimits
from sb3_pgx.envs.path_following import RICH_SCALARS
from sb3_pgx.envs.pid import (
    HAND_TUNED_GAINS,
    GainRanges,
    PIDGains,
    ResidualGains,
    feedback_linearization,
    pid_output,
    point_velocity,
)

SelfController = TypeVar("SelfController", bound="Controller")


def env_attribute(env: Any, name: str) -> Any:
    """Attribute ``name`` of the (first) underlying environment of a gymnasium env, wrapper or SB3 VecEnv."""
    if hasattr(env, "get_attr") and not isinstance(env, gym.Env):
        return env.get_attr(name, indices=[0])[0]
    return getattr(env.unwrapped, name)


def _batch(observation: ArrayLike) -> tuple[NDArray[np.float64], bool]:
    obs = np.asarray(observation, dtype=np.float64)
    return np.atleast_2d(obs), obs.ndim == 1


class Controller:
    """A hand-written policy with SB3's ``predict`` signature, built for an env by :meth:`for_env`.

    Subclasses map constructor parameters to the env attributes that fill them (``env_attributes``) and implement
    :meth:`act` on a batch of observations.
    """

    env_attributes: ClassVar[dict[str, str]] = {}

    @classmethod
    def for_env(cls: type[SelfController], env: Any, **kwargs: Any) -> SelfController:
        """A controller for ``env`` (gymnasium env, wrapper or VecEnv): constructor parameters from the env's attributes
        (``env_attributes``), except those given in ``kwargs``."""
        from_env = {param: env_attribute(env, name) for param, name in cls.env_attributes.items() if param not in kwargs}
        return cls(**from_env, **kwargs)

    def act(self, obs: NDArray[np.float64], state: Any, episode_start: ArrayLike | None) -> tuple[NDArray[np.float32], Any]:
        """Actions ``(n, action_dim)`` and the next state for a batch of observations ``(n, obs_dim)``."""
        raise NotImplementedError

    def predict(
        self,
        observation: ArrayLike,
        state: Any = None,
        episode_start: ArrayLike | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """Normalised actions (one observation or a batch) and the next state, as SB3's ``predict``."""
        obs, single = _batch(observation)
        actions, state = self.act(obs, state, episode_start)
        return (actions[0] if single else actions), state


class PurePursuitController(Controller):
    """Pure pursuit towards the point to follow (x_r, y_r): the arc through it has curvature κ = 2·y_r / (x_r² + y_r²).

    The robot drives at ``cruise_speed``, slowed to ``cruise_speed / (1 + slowdown·|κ|)`` on tight arcs and never
    faster than ``ω_max / |κ|`` (so that ω = u·κ is reachable); a point behind the robot (x_r ≤ 0) makes it turn on the
    spot (at the lowest non-negative speed allowed) towards the point's side. The defaults (full speed, no
    slow-down) had the lowest cross-track error on the default paths in a small grid search.

    :param limits: the robot's limits (``env.unwrapped.limits``)
    :param cruise_speed: speed on straight stretches in m/s, > 0 (clipped to max_speed); ``None``: max_speed
    :param slowdown: curvature slow-down factor in m, ≥ 0
    """

    env_attributes = {"limits": "limits"}

    def __init__(self, limits: UnicycleLimits, cruise_speed: float | None = None, slowdown: float = 0.0) -> None:
        self.limits = limits
        speed = limits.max_speed if cruise_speed is None else check_positive("cruise_speed", cruise_speed)
        self.cruise_speed = min(speed, limits.max_speed)
        self.slowdown = check_non_negative("slowdown", slowdown)

    def act(self, obs: NDArray[np.float64], state: Any, episode_start: ArrayLike | None) -> tuple[NDArray[np.float32], Any]:
        """Normalised ``(a_u, a_ω)`` actions for observations whose first two entries are the point to follow."""
        x, y = obs[:, 0], obs[:, 1]
        kappa = 2.0 * y / np.maximum(x**2 + y**2, 1e-9)
        reachable = self.limits.max_turn_rate / np.maximum(np.abs(kappa), 1e-9)
        speed = np.minimum(self.cruise_speed / (1.0 + self.slowdown * np.abs(kappa)), reachable)
        turn_rate = speed * kappa
        behind = x <= 0.0
        speed = np.where(behind, max(self.limits.min_speed, 0.0), speed)
        turn_rate = np.where(behind, np.where(y >= 0, 1.0, -1.0) * self.limits.max_turn_rate, turn_rate)
        return self.limits.action_from_command(speed, turn_rate), state


class FeedbackLinearizedPIDController(Controller):
    """The feedback-linearised PID path follower with fixed gains, acting on ``PathFollowing-v0`` (rich observation).

    ``state`` is an array ``(n_envs, 2)`` of (∫e in m·s, previous e in m; NaN before the first step), reset where
    ``episode_start`` is true.

    :param limits: the robot's limits (``env.unwrapped.limits``)
    :param dt: the env's time step in s, > 0
    :param gains: the coefficients (:meth:`for_env` passes the env's ``tuned_gains``)
    :param reference_speed: feed-forward speed v_ref along the path in m/s, > 0; ``None``: max_speed
    :param integral_limit: anti-windup bound on ``|∫e dt|`` in m·s, > 0
    """

    env_attributes = {"limits": "limits", "dt": "dt", "gains": "tuned_gains"}

    def __init__(
        self,
        limits: UnicycleLimits,
        dt: float,
        gains: PIDGains = HAND_TUNED_GAINS,
        reference_speed: float | None = None,
        integral_limit: float = 0.5,
    ) -> None:
        self.limits = limits
        self.dt = check_positive("dt", dt)
        self.gains = gains
        speed = limits.max_speed if reference_speed is None else reference_speed
        self.reference_speed = check_positive("reference_speed", speed)
        self.integral_limit = check_positive("integral_limit", integral_limit)

    def act(
        self, obs: NDArray[np.float64], state: NDArray[np.float64] | None, episode_start: ArrayLike | None
    ) -> tuple[NDArray[np.float32], NDArray[np.float64]]:
        """Normalised ``(a_u, a_ω)`` actions and the updated PID memory."""
        if obs.shape[1] < 2 + RICH_SCALARS:
            raise ValueError(
                f"FeedbackLinearizedPIDController needs PathFollowing-v0's observation='rich' (at least {2 + RICH_SCALARS}"
                f" entries), got observations of size {obs.shape[1]}"
            )
        memory = np.tile([0.0, np.nan], (len(obs), 1)) if state is None else np.array(state, dtype=np.float64, copy=True)
        if episode_start is not None:
            memory[np.asarray(episode_start, dtype=bool).reshape(-1)] = [0.0, np.nan]
        heading_error, offset = obs[:, -RICH_SCALARS], obs[:, -RICH_SCALARS + 1]
        error = offset + self.gains.epsilon * np.sin(heading_error)
        correction, integral = pid_output(self.gains, error, memory[:, 0], memory[:, 1], self.dt, self.integral_limit)
        # robot frame: the robot heads along 0, the path along -heading_error
        velocity = point_velocity(-heading_error, self.reference_speed, correction)
        speed, turn_rate = feedback_linearization(velocity, np.zeros_like(error), self.gains.epsilon)
        return self.limits.action_from_command(speed, turn_rate), np.column_stack([integral, error])


class FixedGainsPolicy(Controller):
    """The hand-tuned PID on ``PathFollowingPID-v0``: the action that selects ``gains``, whatever the observation.

    With ``action_mode="residual"`` and the hand-tuned gains as the nominal ones, that action is 0.

    :param gain_map: the env's map from actions to coefficients (``env.unwrapped.gain_map``: its
        :class:`~sb3_pgx.envs.GainRanges` or :class:`~sb3_pgx.envs.ResidualGains`)
    :param gains: the coefficients to select (clipped to what the map reaches; :meth:`for_env` passes the env's
        ``tuned_gains``)
    """

    env_attributes = {"gain_map": "gain_map", "gains": "tuned_gains"}

    def __init__(self, gain_map: GainRanges | ResidualGains, gains: PIDGains = HAND_TUNED_GAINS) -> None:
        self.action = gain_map.action_from_gains(gains)

    def act(self, obs: NDArray[np.float64], state: Any, episode_start: ArrayLike | None) -> tuple[NDArray[np.float32], Any]:
        """The fixed action, once per observation."""
        return np.tile(self.action, (len(obs), 1)), state
