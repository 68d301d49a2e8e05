"""Round obstacles on or near the path, and what the robot's range sensor reports of them.

Each path episode with ``n_obstacles > 0`` places that many discs along the path: at uniform arc-length positions
in the last three quarters of the path (the start stays clear), at a uniform signed lateral offset within
``obstacle_offset`` of the path (so some sit on it and must be driven around), with radii drawn uniformly from
``obstacle_radius``. The robot, a disc of ``robot_radius``, collides when it overlaps one; a collision ends the
episode as a failure.

The observation reports the ``n_observed_obstacles`` nearest obstacles within ``obstacle_range`` of the robot
(nearest first) as (x_r, y_r, radius) in the robot frame, and pads with (``obstacle_range``, 0, 0), a zero-radius
point at the edge of the range, when fewer are in range.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sb3_pgx.envs.kinematics import to_robot_frame
from sb3_pgx.envs.paths import Path

#: where along the path (as t in [0, 1]) obstacles are placed
PLACEMENT = (0.25, 1.0)


@dataclass(frozen=True)
class Obstacles:
    """Discs in the world frame.

    :param centres: ``(n, 2)`` centres in m
    :param radii: ``(n,)`` radii in m
    """

    centres: NDArray[np.float64]
    radii: NDArray[np.float64]

    @classmethod
    def none(cls) -> Obstacles:
        return cls(np.zeros((0, 2)), np.zeros(0))

    @classmethod
    def along(cls, rng: np.random.Generator, path: Path, n: int, radius: tuple[float, float], offset: float) -> Obstacles:
        """``n`` obstacles placed along ``path`` as the module docstring says."""
        t = rng.uniform(*PLACEMENT, size=n)
        lateral = rng.uniform(-offset, offset, size=n)
        radii = rng.uniform(*radius, size=n)
        heading = np.atleast_1d(path.heading(t))
        normal = np.stack([-np.sin(heading), np.cos(heading)], axis=-1)
        return cls(np.atleast_2d(path.position(t)) + lateral[:, None] * normal, radii)

    def clearance(self, position: NDArray[np.float64], robot_radius: float) -> NDArray[np.float64]:
        """Gap in m between a robot at ``position`` and each obstacle (< 0: they overlap)."""
        return np.linalg.norm(self.centres - position, axis=-1) - self.radii - robot_radius

    def collides(self, position: NDArray[np.float64], robot_radius: float) -> bool:
        return bool(len(self.radii)) and bool(np.any(self.clearance(position, robot_radius) < 0))

    def sensed(self, pose: NDArray[np.float64], count: int, sensing_range: float) -> NDArray[np.float64]:
        """``(count, 3)`` rows (x_r, y_r, radius) of the nearest obstacles within ``sensing_range``, padded."""
        rows = np.tile([sensing_range, 0.0, 0.0], (count, 1))
        if not len(self.radii):
            return rows
        distance = np.linalg.norm(self.centres - pose[:2], axis=-1)
        order = [i for i in np.argsort(distance, kind="stable") if distance[i] <= sensing_range][:count]
        if order:
            rows[: len(order), :2] = to_robot_frame(self.centres[order], pose)
            rows[: len(order), 2] = self.radii[order]
        return rows
