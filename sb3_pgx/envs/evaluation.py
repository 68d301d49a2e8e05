"""Path-following metrics for any policy with an SB3-style ``predict`` (SB3 models and the classical controllers)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class EpisodeResult:
    """One evaluation episode.

    :param success: whether the robot reached the end of the path
    :param failure: whether it left the distance bound
    :param episode_return: sum of rewards
    :param mean_cross_track: mean cross-track error over the steps, in m
    :param max_cross_track: largest cross-track error, in m
    :param duration: episode duration in s
    :param trajectory: robot positions ``(n, 2)`` in m
    :param path: path points ``(m, 2)`` in m
    :param cross_track: cross-track error after each step ``(n - 1,)`` in m
    :param mean_effort: mean over the steps of the squared normalised turn rate (ω/ω_max)², in [0, 1]
    :param collision: whether the episode ended on an obstacle
    """

    success: bool
    failure: bool
    episode_return: float
    mean_cross_track: float
    max_cross_track: float
    duration: float
    trajectory: NDArray[np.float64]
    path: NDArray[np.float64]
    cross_track: NDArray[np.float64]
    mean_effort: float = 0.0
    collision: bool = False


def run_episode(policy: Any, env: gym.Env, seed: int | None = None, options: dict[str, Any] | None = None) -> EpisodeResult:
    """Run one deterministic episode of ``policy`` on a (single, non-vectorised) path-following env.

    :param policy: anything with ``predict(obs, state=None, episode_start=None, deterministic=True) -> (action, state)``
    :param env: a ``PathFollowing-v0`` / ``PathFollowingPID-v0`` env, possibly wrapped
    :param seed: reset seed (the same seed gives the same path and start pose on both envs)
    :param options: reset options
    """
    obs, info = env.reset(seed=seed, options=options)
    state, start = None, True
    errors, efforts, total, terminated, truncated = [], [], 0.0, False, False
    while not (terminated or truncated):
        action, state = policy.predict(obs, state=state, episode_start=np.array([start]), deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        start = False
        total += float(reward)
        errors.append(info["cross_track_error"])
        efforts.append(info["effort"])
    success = bool(info["is_success"])
    return EpisodeResult(
        success=success,
        failure=bool(terminated and not success),
        episode_return=total,
        mean_cross_track=float(np.mean(errors)),
        max_cross_track=float(np.max(errors)),
        duration=float(info["time"]),
        trajectory=env.unwrapped.trajectory,  # type: ignore[attr-defined]
        path=env.unwrapped.path.points,  # type: ignore[attr-defined]
        cross_track=np.asarray(errors, dtype=np.float64),
        mean_effort=float(np.mean(efforts)),
        collision=bool(info.get("collision", False)),
    )


def summarize(results: Sequence[EpisodeResult]) -> dict[str, float]:
    """Completion rate, mean and max cross-track error (m), mean effort (ω/ω_max)², collision rate, mean time to
    finish of completed episodes (s, NaN if none) and mean return over ``results``."""
    finished = [r.duration for r in results if r.success]
    return {
        "completion_rate": float(np.mean([r.success for r in results])),
        "mean_cross_track": float(np.mean([r.mean_cross_track for r in results])),
        "max_cross_track": float(np.max([r.max_cross_track for r in results])),
        "mean_effort": float(np.mean([r.mean_effort for r in results])),
        "collision_rate": float(np.mean([r.collision for r in results])),
        "time_to_finish": float(np.mean(finished)) if finished else float("nan"),
        "mean_return": float(np.mean([r.episode_return for r in results])),
    }


def plot_trajectories(ax: Any, results: dict[str, EpisodeResult], title: str = "") -> None:
    """Draw the path of one episode and every policy's trajectory on it into the matplotlib axes ``ax``.

    :param ax: a matplotlib ``Axes``
    :param results: one episode per policy name, all on the same path (same reset seed)
    :param title: axes title
    """
    first = next(iter(results.values()))
    ax.plot(first.path[:, 0], first.path[:, 1], color="0.75", lw=5, label="path", zorder=1)
    ax.plot(*first.path[0], "o", color="0.4")
    ax.plot(*first.path[-1], "s", color="0.4")
    for name, result in results.items():
        outcome = "done" if result.success else ("failed" if result.failure else "timed out")
        label = f"{name}: {outcome}, mean e {result.mean_cross_track:.3f} m"
        ax.plot(result.trajectory[:, 0], result.trajectory[:, 1], lw=1.3, label=label, zorder=2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
