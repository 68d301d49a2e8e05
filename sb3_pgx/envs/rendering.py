"""Drawing of the path-following scene with matplotlib's Agg canvas (no display or pygame needed)."""

from __future__ import annotations

import os
import sys
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass
class Scene:
    """What one frame shows, all in world coordinates (m, rad).

    :param path: path points ``(n, 2)``
    :param trace: positions the robot has visited ``(k, 2)``
    :param pose: robot pose ``(x, y, θ)``
    :param targets: points the robot is asked to follow ``(m, 2)``
    :param holonomic_point: the PID controller's point ε ahead of the robot, if any
    :param caption: text drawn in the corner (time, errors)
    :param obstacles: ``(k, 3)`` rows (x, y, radius) of obstacles
    """

    path: NDArray[np.float64]
    trace: NDArray[np.float64]
    pose: NDArray[np.float64]
    targets: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    holonomic_point: NDArray[np.float64] | None = None
    caption: str = ""
    obstacles: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))


class SceneRenderer:
    """Draws :class:`Scene` objects into RGB arrays of ``size`` x ``size`` pixels.

    :param size: image width and height in pixels, > 0
    :param robot_size: drawn length of the robot in m
    """

    def __init__(self, size: int = 400, robot_size: float = 0.25) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.size = size
        self.robot_size = robot_size
        self.figure = Figure(figsize=(size / 100, size / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.figure)
        self.axes = self.figure.add_axes((0.0, 0.0, 1.0, 1.0))

    def draw(self, scene: Scene) -> NDArray[np.uint8]:
        """The frame as a ``(size, size, 3)`` uint8 array."""
        from matplotlib.patches import Circle

        ax = self.axes
        ax.clear()
        ax.set_axis_off()
        ax.plot(scene.path[:, 0], scene.path[:, 1], color="0.6", lw=2, label="path")
        ax.plot(*scene.path[0], "o", color="0.6", ms=5)
        ax.plot(*scene.path[-1], "s", color="0.3", ms=6)
        if len(scene.trace):
            ax.plot(scene.trace[:, 0], scene.trace[:, 1], color="tab:blue", lw=1.5)
        if len(scene.targets):
            ax.plot(scene.targets[:, 0], scene.targets[:, 1], "x", color="tab:red", ms=7, mew=2)
        if scene.holonomic_point is not None:
            ax.plot(*scene.holonomic_point, ".", color="tab:green", ms=8)
        for x, y, radius in scene.obstacles:
            ax.add_patch(Circle((x, y), radius, color="0.25"))
        ax.add_patch(self._robot_patch(scene.pose))
        everything = np.vstack([scene.path, scene.trace.reshape(-1, 2), scene.pose[None, :2]])
        low, high = everything.min(axis=0), everything.max(axis=0)
        centre, half = (low + high) / 2, max(float(np.max(high - low)) / 2, 0.5) + 0.4
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal")
        if scene.caption:
            ax.text(0.02, 0.98, scene.caption, transform=ax.transAxes, va="top", fontsize=8, family="monospace")
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def _robot_patch(self, pose: NDArray[np.float64]) -> Any:
        from matplotlib.patches import Polygon

        x, y, theta = pose
        r = self.robot_size
        corners = np.array([[r * 0.6, 0.0], [-r * 0.4, r * 0.35], [-r * 0.4, -r * 0.35]])
        cos, sin = np.cos(theta), np.sin(theta)
        world = np.column_stack([x + cos * corners[:, 0] - sin * corners[:, 1], y + sin * corners[:, 0] + cos * corners[:, 1]])
        return Polygon(world, closed=True, color="tab:orange")


#: matplotlib's backends that draw into files or buffers, never a window
NON_INTERACTIVE_BACKENDS = frozenset({"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"})
#: on Linux, a window needs one of these environment variables (X11, Wayland)
DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY")


def display_available() -> bool:
    """Whether a window can be opened: a display (on Linux ``DISPLAY`` or ``WAYLAND_DISPLAY`` is set) and an
    interactive matplotlib backend (e.g. not ``MPLBACKEND=Agg``)."""
    if sys.platform.startswith("linux") and not any(os.environ.get(variable) for variable in DISPLAY_VARIABLES):
        return False
    import matplotlib

    return matplotlib.get_backend().lower() not in NON_INTERACTIVE_BACKENDS


class HumanViewer:
    """Shows frames in a matplotlib window at ``fps`` frames per second; does nothing (one warning) without a display.

    :param fps: frames per second, > 0
    """

    def __init__(self, fps: float) -> None:
        self.fps = fps
        self._image: Any = None
        self._figure: Any = None
        self._enabled = display_available()
        if not self._enabled:
            warnings.warn(
                "render_mode='human' but no display or no interactive matplotlib backend is available: frames are not shown",
                stacklevel=3,
            )

    def show(self, frame: NDArray[np.uint8]) -> None:
        if not self._enabled:
            return
        import matplotlib.pyplot as plt

        if self._figure is None:
            plt.ion()
            self._figure = plt.figure("PathFollowing")
            self._image = self._figure.add_axes((0.0, 0.0, 1.0, 1.0)).imshow(frame)
            self._figure.axes[0].set_axis_off()
        else:
            self._image.set_data(frame)
        plt.pause(1.0 / self.fps)

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
