"""A differential-drive robot simulated in MuJoCo: the physics counterpart of the kinematic unicycle.

The robot is a 2 kg chassis on two driven wheels (radius 5 cm, 30 cm apart, on hinge joints under velocity
actuators) and a passive ball caster behind them, on a floor with rubber-on-concrete friction. A command (u, ω) is
turned into wheel-speed targets with the nominal radius and wheel base, ω_R,L = (u ± ω b/2) / r; the velocity
actuators apply torque ``kv``·(target − wheel speed), limited to ``max_torque``, so the robot has inertia, its
wheels can slip on the floor, and the realised motion lags and differs from the command, unlike the kinematic model.
Contacts use MuJoCo's elliptic friction cones: the default pyramidal cones are not isotropic in the floor plane,
and with them a robot starting at a heading other than a multiple of 90° turned as it set off.
The pose (x, y, θ) is read from the chassis's free joint; the path-following envs use it like the unicycle's.

Needs the ``mujoco`` package (``pip install sb3-pgx[mujoco]``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: nominal geometry (m) shared by the model and the command-to-wheel conversion
WHEEL_RADIUS = 0.05
WHEEL_BASE = 0.30

_MODEL = """
<mujoco model="differential_drive">
  <compiler angle="degree"/>
  <option timestep="{timestep}" integrator="implicitfast" cone="elliptic"/>
  <default>
    <geom friction="{friction} 0.005 0.0001" condim="3"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="50 50 0.1"/>
    <body name="chassis" pos="0 0 {radius}">
      <freejoint name="chassis"/>
      <geom name="body" type="box" size="0.14 0.1 0.02" pos="-0.04 0 0.03" mass="{mass}"/>
      <body name="left_wheel" pos="0 {half_base} 0">
        <joint name="left" type="hinge" axis="0 1 0" damping="0.001"/>
        <geom type="cylinder" size="{radius} 0.012" euler="90 0 0" mass="0.15"/>
      </body>
      <body name="right_wheel" pos="0 -{half_base} 0">
        <joint name="right" type="hinge" axis="0 1 0" damping="0.001"/>
        <geom type="cylinder" size="{radius} 0.012" euler="90 0 0" mass="0.15"/>
      </body>
      <body name="caster" pos="-0.15 0 {caster_z}">
        <joint type="ball" damping="0.0001"/>
        <geom type="sphere" size="{caster_radius}" mass="0.05" friction="0.3 0.005 0.0001"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <velocity name="left" joint="left" kv="{kv}" forcerange="-{max_torque} {max_torque}" forcelimited="true"/>
    <velocity name="right" joint="right" kv="{kv}" forcerange="-{max_torque} {max_torque}" forcelimited="true"/>
  </actuator>
</mujoco>
"""


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as error:  # pragma: no cover - depends on the installed extras
        raise ImportError("robot='mujoco' needs the mujoco package: pip install sb3-pgx[mujoco]") from error
    return mujoco


def substeps(dt: float, timestep: float) -> int:
    """MuJoCo steps per env step; ``ValueError`` unless ``dt`` is a whole number (≥ 1) of timesteps."""
    n = round(dt / timestep)
    if n < 1 or abs(n * timestep - dt) > 1e-9 * max(dt, 1.0):
        raise ValueError(f"dt must be a multiple of the MuJoCo robot's timestep {timestep} s, got {dt!r}")
    return n


class MujocoDifferentialDrive:
    """The MuJoCo robot: reset to a pose, drive with (u, ω) for ``dt`` seconds, read the pose back.

    :param timestep: MuJoCo's integration step in s, > 0
    :param kv: velocity actuators' gain in N·m·s/rad, > 0
    :param max_torque: actuator torque limit per wheel in N·m, > 0
    :param friction: sliding friction coefficient between the wheels and the floor, > 0
    :param mass: chassis mass in kg, > 0
    """

    def __init__(
        self, timestep: float = 0.005, kv: float = 0.5, max_torque: float = 0.3, friction: float = 0.9, mass: float = 2.0
    ) -> None:
        mujoco = _mujoco()
        caster_radius = 0.02
        xml = _MODEL.format(
            timestep=timestep,
            friction=friction,
            radius=WHEEL_RADIUS,
            half_base=WHEEL_BASE / 2,
            mass=mass,
            kv=kv,
            max_torque=max_torque,
            caster_radius=caster_radius,
            caster_z=caster_radius - WHEEL_RADIUS,
        )
        self.model: Any = mujoco.MjModel.from_xml_string(xml)
        self.data: Any = mujoco.MjData(self.model)
        self.timestep = timestep

    def reset(self, pose: NDArray[np.float64]) -> None:
        """Put the robot at rest at ``pose`` (x, y, θ) on the floor."""
        _mujoco().mj_resetData(self.model, self.data)
        x, y, theta = pose
        self.data.qpos[:7] = [x, y, WHEEL_RADIUS, math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2)]
        _mujoco().mj_forward(self.model, self.data)

    def step(self, speed: float, turn_rate: float, dt: float) -> NDArray[np.float64]:
        """Drive with wheel-speed targets for (u, ω) during ``dt`` seconds (a multiple of the timestep); the pose
        (x, y, θ) afterwards."""
        half_base = WHEEL_BASE / 2
        self.data.ctrl[:] = [(speed - turn_rate * half_base) / WHEEL_RADIUS, (speed + turn_rate * half_base) / WHEEL_RADIUS]
        _mujoco().mj_step(self.model, self.data, nstep=substeps(dt, self.timestep))
        return self.pose()

    def pose(self) -> NDArray[np.float64]:
        """The chassis pose (x, y, θ) in m, m, rad (θ in [-π, π))."""
        x, y = self.data.qpos[0], self.data.qpos[1]
        w, qx, qy, qz = self.data.qpos[3:7]
        theta = math.atan2(2 * (w * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        return np.array([x, y, (theta + math.pi) % (2 * math.pi) - math.pi])

    def body_velocity(self) -> tuple[float, float]:
        """The chassis's forward speed (m/s) and turn rate (rad/s) now."""
        theta = self.pose()[2]
        vx, vy = self.data.qvel[0], self.data.qvel[1]
        return float(vx * math.cos(theta) + vy * math.sin(theta)), float(self.data.qvel[5])
