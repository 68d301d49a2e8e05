"""Feedback-linearised PID path following (the extension's low-level controller).

The robot is replaced by a holonomic point p at distance ε ahead of it on its heading,
p = (x + ε cos θ, y + ε sin θ). Any velocity ṗ can be produced exactly by

    u = ṗ_x cos θ + ṗ_y sin θ,        ω = (−ṗ_x sin θ + ṗ_y cos θ) / ε

(feedback linearisation; singular at ε = 0). The point is driven along the path by the path's feed-forward
velocity and back onto it by a PID on its signed distance e from the path (e > 0: left of the path):

    ṗ = v_ref · t̂ − (K_p e + K_i ∫e dt + K_d ė) · n̂

with t̂ the path's unit tangent and n̂ its left normal at the point closest to p. Units: e in m, so K_p in 1/s,
K_i in 1/s², K_d dimensionless, ε in m. All functions here take NumPy arrays (one entry per robot) or floats.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sb3_pgx.common.checks import check_non_negative, check_positive, check_range


@dataclass(frozen=True)
class PIDGains:
    """Controller coefficients.

    :param kp: proportional gain K_p in 1/s, ≥ 0
    :param ki: integral gain K_i in 1/s², ≥ 0
    :param kd: derivative gain K_d (dimensionless), ≥ 0
    :param epsilon: offset ε of the holonomic point ahead of the robot, in m, > 0
    """

    kp: float
    ki: float
    kd: float
    epsilon: float

    def __post_init__(self) -> None:
        check_non_negative("kp", self.kp)
        check_non_negative("ki", self.ki)
        check_non_negative("kd", self.kd)
        check_positive("epsilon", self.epsilon)


@dataclass(frozen=True)
class GainRanges:
    """Ranges of the coefficients an agent may choose, and the affine map from actions in [-1, 1]^4 to them.

    The action order is (K_p, K_i, K_d, ε); action -1 is the low end of each range, +1 the high end.

    :param kp: (low, high) of K_p in 1/s, 0 <= low < high
    :param ki: (low, high) of K_i in 1/s², 0 <= low < high
    :param kd: (low, high) of K_d, 0 <= low < high
    :param epsilon: (low, high) of ε in m, 0 < low < high
    """

    kp: tuple[float, float] = (0.0, 5.0)
    ki: tuple[float, float] = (0.0, 2.0)
    kd: tuple[float, float] = (0.0, 1.0)
    epsilon: tuple[float, float] = (0.05, 0.5)

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", check_range("kp_range", self.kp, 0.0))
        object.__setattr__(self, "ki", check_range("ki_range", self.ki, 0.0))
        object.__setattr__(self, "kd", check_range("kd_range", self.kd, 0.0))
        object.__setattr__(self, "epsilon", check_range("epsilon_range", self.epsilon, 0.0, open_minimum=True))

    @property
    def _bounds(self) -> NDArray[np.float64]:
        return np.array([self.kp, self.ki, self.kd, self.epsilon], dtype=np.float64)

    def gains_from_action(self, action: ArrayLike) -> PIDGains:
        """The coefficients for an action in [-1, 1]^4 (clipped)."""
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(4), -1.0, 1.0)
        low, high = self._bounds.T
        kp, ki, kd, epsilon = low + (a + 1.0) / 2.0 * (high - low)
        return PIDGains(float(kp), float(ki), float(kd), float(epsilon))

    def action_from_gains(self, gains: PIDGains) -> NDArray[np.float32]:
        """The action in [-1, 1]^4 that selects ``gains`` (clipped to the ranges)."""
        low, high = self._bounds.T
        values = np.array([gains.kp, gains.ki, gains.kd, gains.epsilon])
        return np.clip(2.0 * (values - low) / (high - low) - 1.0, -1.0, 1.0).astype(np.float32)


#: Hand-tuned coefficients (K_p in 1/s, K_i in 1/s², K_d, ε in m) for the default robot (0.5 m/s, 1.5 rad/s, dt 0.1 s),
#: chosen by a grid search on 20 random paths (seeds 0-19): lowest mean cross-track error among the settings whose
#: turn rate does not chatter (K_p = 8, ε = 0.05 halves the error again but flips ω on most steps).
HAND_TUNED_GAINS = PIDGains(kp=4.0, ki=0.3, kd=0.1, epsilon=0.1)

#: Coefficients for the MuJoCo robot (``robot="mujoco"``), from the grid search of ``benchmarks/tune_pid_gains.py``
#: on 10 random paths (report ``benchmarks/results/pid_gains_mujoco.md``): lowest mean cross-track error among the
#: settings whose turn rate changes sign on at most one step in five. The kinematic robot's gains make the physical
#: robot's turn rate change sign on about a third of the steps.
MUJOCO_TUNED_GAINS = PIDGains(kp=2.0, ki=0.3, kd=0.05, epsilon=0.1)

#: The fixed gains tuned for each robot of the path-following envs (``env.unwrapped.tuned_gains``).
TUNED_GAINS = {"kinematic": HAND_TUNED_GAINS, "mujoco": MUJOCO_TUNED_GAINS}


@dataclass(frozen=True)
class ResidualGains:
    """Coefficients as bounded multiplicative residuals around nominal ones, on a log scale.

    Action ``a ∈ [-1, 1]^4`` (order K_p, K_i, K_d, ε) selects ``nominal · factor^a`` per coefficient: action 0 is
    exactly the nominal gains, ±1 multiplies or divides them by ``factor``. A log scale suits gains, whose
    effect depends on their ratio to a good value, not on their difference from it.

    :param nominal: the gains at action 0, every coefficient > 0
    :param factor: the largest multiplicative change, > 1
    """

    nominal: PIDGains = HAND_TUNED_GAINS
    factor: float = 2.0

    def __post_init__(self) -> None:
        for name, value in zip(("kp", "ki", "kd", "epsilon"), self._nominal):
            if not value > 0:
                raise ValueError(f"nominal_gains.{name} must be > 0 for action_mode='residual', got {value!r}")
        if not (isinstance(self.factor, numbers.Real) and math.isfinite(self.factor) and self.factor > 1):
            raise ValueError(f"residual_factor must be a finite number > 1, got {self.factor!r}")

    @property
    def _nominal(self) -> NDArray[np.float64]:
        return np.array([self.nominal.kp, self.nominal.ki, self.nominal.kd, self.nominal.epsilon], dtype=np.float64)

    def gains_from_action(self, action: ArrayLike) -> PIDGains:
        """The coefficients for an action in [-1, 1]^4 (clipped)."""
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(4), -1.0, 1.0)
        kp, ki, kd, epsilon = self._nominal * self.factor**a
        return PIDGains(float(kp), float(ki), float(kd), float(epsilon))

    def action_from_gains(self, gains: PIDGains) -> NDArray[np.float32]:
        """The action in [-1, 1]^4 that selects ``gains`` (clipped to the reachable band; 0 for the nominal gains)."""
        values = np.array([gains.kp, gains.ki, gains.kd, gains.epsilon], dtype=np.float64)
        with np.errstate(divide="ignore"):
            action = np.log(values / self._nominal) / math.log(self.factor)
        return np.clip(action, -1.0, 1.0).astype(np.float32)


def pid_output(
    gains: PIDGains,
    error: ArrayLike,
    integral: ArrayLike,
    previous_error: ArrayLike,
    dt: float,
    integral_limit: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One PID update: returns ``(K_p e + K_i ∫e + K_d ė, new ∫e)``.

    :param gains: the coefficients
    :param error: signed error e in m
    :param integral: ∫e dt so far, in m·s
    :param previous_error: e at the previous step in m; NaN at the first step of an episode (then ė = 0)
    :param dt: time step in s
    :param integral_limit: anti-windup bound on ``|∫e dt|`` in m·s
    """
    e = np.asarray(error, dtype=np.float64)
    new_integral = np.clip(np.asarray(integral, dtype=np.float64) + e * dt, -integral_limit, integral_limit)
    derivative = np.nan_to_num((e - np.asarray(previous_error, dtype=np.float64)) / dt, nan=0.0)
    return gains.kp * e + gains.ki * new_integral + gains.kd * derivative, new_integral


def point_velocity(path_heading: ArrayLike, reference_speed: float, correction: ArrayLike) -> NDArray[np.float64]:
    """ṗ = v_ref · t̂ − correction · n̂ for the path tangent at ``path_heading`` (rad), shape ``(..., 2)`` in m/s."""
    psi = np.asarray(path_heading, dtype=np.float64)
    c = np.asarray(correction, dtype=np.float64)
    return np.stack([reference_speed * np.cos(psi) + c * np.sin(psi), reference_speed * np.sin(psi) - c * np.cos(psi)], -1)


def feedback_linearization(
    velocity: ArrayLike, heading: ArrayLike, epsilon: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(u, ω)`` in m/s and rad/s that move the point ε ahead of a robot with ``heading`` (rad) at ``velocity``.

    :param velocity: desired velocity ṗ of the holonomic point, ``(..., 2)`` in m/s, same frame as ``heading``
    :param heading: robot heading θ in rad
    :param epsilon: offset ε in m, > 0
    """
    v = np.asarray(velocity, dtype=np.float64)
    theta = np.asarray(heading, dtype=np.float64)
    cos, sin = np.cos(theta), np.sin(theta)
    return v[..., 0] * cos + v[..., 1] * sin, (-v[..., 0] * sin + v[..., 1] * cos) / epsilon
