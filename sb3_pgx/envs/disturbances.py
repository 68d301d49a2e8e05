"""Model mismatch for the path-following robot: sensor noise, a drive train with lag, limits and slip, and robot
parameters that differ from the ones the controller was designed for.

On a perfect kinematic model a well-tuned PID is close to optimal; learned control earns its place where the
robot differs from the model. :class:`Disturbances` lists the effects, each off at its default; the preset
``"realistic"`` (:data:`PRESETS`) turns them all on at magnitudes typical of a small indoor differential-drive
robot. :class:`DriveTrain` applies them to the commanded ``(u, ω)`` step by step:

1. the command becomes wheel speeds with the *nominal* wheel radius r and wheel base b,
   ω_R = (u + ω b/2) / r and ω_L = (u − ω b/2) / r;
2. wheel-speed saturation: if either wheel would exceed ``max_wheel_speed``, both are scaled down by the same
   factor (the arc's curvature is kept, the robot slows);
3. first-order actuation lag with time constant ``actuation_lag`` (exact discretisation, 1 − e^(−dt/τ));
4. bounded acceleration: each wheel's rim speed changes by at most ``max_acceleration``·dt per step;
5. the robot moves with its *true* wheel radius and base, drawn per episode within ±``parameter_mismatch``
   of the nominal ones;
6. speed-dependent under-steer (wheel slip): the turn rate realised is ω·(1 − ``slip``·``|u|``/u_max).

Sensor noise: the pose the controller or agent sees is the true pose plus Gaussian noise (``position_noise`` m on
each coordinate, ``heading_noise`` rad), drawn afresh every step. Metrics (cross-track error, success) always
use the true pose.

All random draws come from a generator seeded from the reset seed, separate from the one that draws paths and
start poses, so that a seed gives the same path with and without disturbances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from sb3_pgx.common.checks import check_between, check_fraction, check_non_negative, check_positive


@dataclass(frozen=True)
class Disturbances:
    """What differs between the robot and its kinematic model (every effect off at its default).

    :param position_noise: standard deviation of the measured x and y, in m, ≥ 0
    :param heading_noise: standard deviation of the measured heading, in rad, ≥ 0
    :param actuation_lag: time constant of the wheels' first-order response, in s, ≥ 0 (0: no lag)
    :param max_acceleration: bound on each wheel's rim acceleration, in m/s², > 0; ``None``: unbounded
    :param max_wheel_speed: wheel speed saturation, in rad/s, > 0; ``None``: none
    :param slip: under-steer at full speed: the turn rate realised is ω·(1 − slip·``|u|``/u_max), in [0, 1)
    :param parameter_mismatch: the true wheel radius and wheel base are drawn per episode uniformly within this
        fraction of the nominal ones, in [0, 0.5)
    :param wheel_radius: nominal wheel radius r, in m, > 0
    :param wheel_base: nominal distance b between the wheels, in m, > 0
    """

    position_noise: float = 0.0
    heading_noise: float = 0.0
    actuation_lag: float = 0.0
    max_acceleration: float | None = None
    max_wheel_speed: float | None = None
    slip: float = 0.0
    parameter_mismatch: float = 0.0
    wheel_radius: float = 0.05
    wheel_base: float = 0.3

    def __post_init__(self) -> None:
        check_non_negative("position_noise", self.position_noise)
        check_non_negative("heading_noise", self.heading_noise)
        check_non_negative("actuation_lag", self.actuation_lag)
        check_positive("max_acceleration", self.max_acceleration, allow_none=True)
        check_positive("max_wheel_speed", self.max_wheel_speed, allow_none=True)
        check_fraction("slip", self.slip, closed_above=False)
        check_between("parameter_mismatch", self.parameter_mismatch, 0.0, 0.5)
        if self.parameter_mismatch >= 0.5:
            raise ValueError(f"parameter_mismatch must be in [0, 0.5), got {self.parameter_mismatch!r}")
        check_positive("wheel_radius", self.wheel_radius)
        check_positive("wheel_base", self.wheel_base)

    @property
    def affects_drive(self) -> bool:
        """Whether the realised (u, ω) can differ from the command."""
        return bool(
            self.actuation_lag > 0
            or self.max_acceleration is not None
            or self.max_wheel_speed is not None
            or self.slip > 0
            or self.parameter_mismatch > 0
        )

    @property
    def senses_noise(self) -> bool:
        """Whether the measured pose differs from the true one."""
        return self.position_noise > 0 or self.heading_noise > 0


#: Named presets. ``"realistic"``: 5 mm and 0.01 rad of pose noise, a 0.1 s wheel lag, 1 m/s² rim acceleration,
#: wheels saturating at 12 rad/s (full speed and full turn rate together exceed it), 10 % under-steer at full
#: speed, and wheel radius and base within ±10 % of nominal.
PRESETS: dict[str, Disturbances] = {
    "realistic": Disturbances(
        position_noise=0.005,
        heading_noise=0.01,
        actuation_lag=0.1,
        max_acceleration=1.0,
        max_wheel_speed=12.0,
        slip=0.1,
        parameter_mismatch=0.1,
    ),
}


def make_disturbances(value: Any) -> Disturbances | None:
    """The :class:`Disturbances` for an env's ``disturbances`` keyword: ``None``, a preset name, a ``dict`` of
    :class:`Disturbances` fields (optionally with ``"preset"``, whose values the others override), or an instance."""
    if value is None or isinstance(value, Disturbances):
        return value
    if isinstance(value, str):
        if value not in PRESETS:
            raise ValueError(f"disturbances must be None, one of {sorted(PRESETS)}, a dict or Disturbances, got {value!r}")
        return PRESETS[value]
    if isinstance(value, dict):
        known = {field.name for field in fields(Disturbances)}
        unknown = sorted(set(value) - known - {"preset"})
        if unknown:
            raise ValueError(f"disturbances: unknown key(s) {unknown}; allowed: {sorted(known | {'preset'})}")
        overrides = {key: item for key, item in value.items() if key != "preset"}
        return replace(make_disturbances(value.get("preset", None)) or Disturbances(), **overrides)
    raise TypeError(f"disturbances must be None, a preset name, a dict or Disturbances, got {type(value).__name__}")


class DriveTrain:
    """The robot's wheels between the commanded and the realised ``(u, ω)`` (see the module docstring).

    :param disturbances: the effects to apply
    :param max_speed: the robot's u_max in m/s (scales the under-steer)
    :param dt: the time step in s
    """

    def __init__(self, disturbances: Disturbances, max_speed: float, dt: float) -> None:
        self.disturbances = disturbances
        self.max_speed = max_speed
        self.dt = dt
        lag = disturbances.actuation_lag
        self._response = 1.0 - math.exp(-dt / lag) if lag > 0 else 1.0
        self.wheel_radius = disturbances.wheel_radius
        self.wheel_base = disturbances.wheel_base
        self._wheels = np.zeros(2)  # (left, right) in rad/s

    def reset(self, rng: np.random.Generator) -> None:
        """Start an episode at rest, with true wheel radius and base drawn from ``rng``."""
        spread = self.disturbances.parameter_mismatch
        radius_factor, base_factor = rng.uniform(1.0 - spread, 1.0 + spread, size=2) if spread > 0 else (1.0, 1.0)
        self.wheel_radius = self.disturbances.wheel_radius * float(radius_factor)
        self.wheel_base = self.disturbances.wheel_base * float(base_factor)
        self._wheels = np.zeros(2)

    def apply(self, speed: float, turn_rate: float) -> tuple[float, float]:
        """The ``(u, ω)`` in m/s and rad/s the robot realises this step for a commanded ``(speed, turn_rate)``."""
        d = self.disturbances
        half_base = d.wheel_base / 2
        target = np.array([speed - turn_rate * half_base, speed + turn_rate * half_base]) / d.wheel_radius
        if d.max_wheel_speed is not None:
            fastest = float(np.max(np.abs(target)))
            if fastest > d.max_wheel_speed:
                target *= d.max_wheel_speed / fastest
        change = self._response * (target - self._wheels)
        if d.max_acceleration is not None:
            bound = d.max_acceleration * self.dt / d.wheel_radius
            change = np.clip(change, -bound, bound)
        self._wheels = self._wheels + change
        left, right = self._wheels * self.wheel_radius
        realised_speed = (left + right) / 2
        realised_turn = (right - left) / self.wheel_base
        realised_turn *= 1.0 - d.slip * min(abs(realised_speed) / self.max_speed, 1.0)
        return float(realised_speed), float(realised_turn)
