"""Unicycle (differential-drive) kinematics, the robot frame, and the action scaling of the path-following envs.

The robot state is the pose ``(x, y, θ)``: position in metres in the world frame and heading in radians,
measured anticlockwise from the world x axis. The controls are the forward speed ``u`` (m/s) and the turn
rate ``ω`` (rad/s)::

    ẋ = u cos θ,   ẏ = u sin θ,   θ̇ = ω
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sb3_pgx.common.checks import check_between, check_choice, check_positive

INTEGRATORS = ("exact", "rk4")


def wrap_angle(angle: ArrayLike) -> NDArray[np.float64]:
    """Angle(s) in radians wrapped to [-π, π)."""
    return (np.asarray(angle, dtype=np.float64) + np.pi) % (2 * np.pi) - np.pi


def unicycle_derivative(pose: NDArray[np.float64], speed: float, turn_rate: float) -> NDArray[np.float64]:
    """Time derivative ``(ẋ, ẏ, θ̇)`` of the pose.

    :param pose: ``(x, y, θ)`` in m, m, rad
    :param speed: forward speed ``u`` in m/s
    :param turn_rate: turn rate ``ω`` in rad/s
    """
    return np.array([speed * np.cos(pose[2]), speed * np.sin(pose[2]), turn_rate])


def unicycle_step(
    pose: ArrayLike, speed: float, turn_rate: float, dt: float, integrator: str = "exact"
) -> NDArray[np.float64]:
    """The pose after holding ``(speed, turn_rate)`` constant for ``dt`` seconds.

    ``"exact"`` is the closed-form solution (an arc of radius u/ω, a straight segment when ω = 0), written with
    the chord factor sin(ωdt/2)/(ωdt/2) so that it has no special case at ω = 0. ``"rk4"`` is one classical
    fourth-order Runge-Kutta step of the same ODE. The returned heading is wrapped to [-π, π).

    :param pose: ``(x, y, θ)`` in m, m, rad
    :param speed: forward speed ``u`` in m/s
    :param turn_rate: turn rate ``ω`` in rad/s
    :param dt: time step in s
    :param integrator: ``"exact"`` or ``"rk4"``
    """
    check_choice("integrator", integrator, INTEGRATORS)
    state = np.asarray(pose, dtype=np.float64)
    if integrator == "exact":
        turn = turn_rate * dt
        chord = speed * dt * np.sinc(turn / (2 * np.pi))  # np.sinc(x) = sin(πx)/(πx)
        middle = state[2] + turn / 2
        new = state + np.array([chord * np.cos(middle), chord * np.sin(middle), turn])
    else:
        k1 = unicycle_derivative(state, speed, turn_rate)
        k2 = unicycle_derivative(state + dt / 2 * k1, speed, turn_rate)
        k3 = unicycle_derivative(state + dt / 2 * k2, speed, turn_rate)
        k4 = unicycle_derivative(state + dt * k3, speed, turn_rate)
        new = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    new[2] = wrap_angle(new[2])
    return new


def to_robot_frame(points: ArrayLike, pose: ArrayLike) -> NDArray[np.float64]:
    """World points ``(..., 2)`` expressed in the robot frame (x_r ahead of the robot, y_r to its left), in m.

    :param points: world coordinates in m, shape ``(2,)`` or ``(n, 2)``
    :param pose: robot pose ``(x, y, θ)`` in m, m, rad
    """
    x, y, theta = np.asarray(pose, dtype=np.float64)
    delta = np.asarray(points, dtype=np.float64) - np.array([x, y])
    cos, sin = np.cos(theta), np.sin(theta)
    return np.stack([cos * delta[..., 0] + sin * delta[..., 1], -sin * delta[..., 0] + cos * delta[..., 1]], axis=-1)


def to_world_frame(points: ArrayLike, pose: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`to_robot_frame`: robot-frame points ``(..., 2)`` in world coordinates, in m."""
    x, y, theta = np.asarray(pose, dtype=np.float64)
    local = np.asarray(points, dtype=np.float64)
    cos, sin = np.cos(theta), np.sin(theta)
    return np.stack([x + cos * local[..., 0] - sin * local[..., 1], y + sin * local[..., 0] + cos * local[..., 1]], axis=-1)


@dataclass(frozen=True)
class UnicycleLimits:
    """Physical limits of the robot and the affine map between them and normalised actions in [-1, 1].

    Action ``-1`` is ``min_speed`` / ``-max_turn_rate``, ``+1`` is ``max_speed`` / ``+max_turn_rate``.

    :param max_speed: highest forward speed in m/s, > 0
    :param max_turn_rate: highest turn rate magnitude in rad/s, > 0
    :param min_speed: lowest forward speed in m/s, in [-max_speed, max_speed) (0: the robot never reverses)
    """

    max_speed: float = 0.5
    max_turn_rate: float = 1.5
    min_speed: float = 0.0

    def __post_init__(self) -> None:
        check_positive("max_speed", self.max_speed)
        check_positive("max_turn_rate", self.max_turn_rate)
        check_between("min_speed", self.min_speed, -self.max_speed, self.max_speed)
        if self.min_speed >= self.max_speed:
            raise ValueError(f"min_speed must be in [{-self.max_speed}, {self.max_speed}), got {self.min_speed}")

    def command_from_action(self, action: ArrayLike) -> tuple[float, float]:
        """``(u, ω)`` in m/s and rad/s for a normalised action ``(a_u, a_ω)``, each clipped to [-1, 1]."""
        a_u, a_omega = np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
        speed = self.min_speed + (a_u + 1.0) / 2.0 * (self.max_speed - self.min_speed)
        return float(speed), float(a_omega * self.max_turn_rate)

    def action_from_command(self, speed: ArrayLike, turn_rate: ArrayLike) -> NDArray[np.float32]:
        """Normalised actions ``(..., 2)`` in [-1, 1] for commands in m/s and rad/s (clipped to the limits)."""
        a_u = 2.0 * (np.asarray(speed, dtype=np.float64) - self.min_speed) / (self.max_speed - self.min_speed) - 1.0
        a_omega = np.asarray(turn_rate, dtype=np.float64) / self.max_turn_rate
        return np.clip(np.stack([a_u, a_omega], axis=-1), -1.0, 1.0).astype(np.float32)

    def clip(self, speed: float, turn_rate: float) -> tuple[float, float]:
        """``(u, ω)`` clipped to the limits."""
        return (
            float(np.clip(speed, self.min_speed, self.max_speed)),
            float(np.clip(turn_rate, -self.max_turn_rate, self.max_turn_rate)),
        )
