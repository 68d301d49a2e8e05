"""Grid search of the feedback-linearised PID's gains for a robot: the fixed gains its controllers use.

    python benchmarks/tune_pid_gains.py --robot mujoco --out benchmarks/results/pid_gains_mujoco.md

Every setting drives ``PathFollowingPID-v0`` (with ``--robot``) over ``--n-paths`` paths, reset seeds 0, 1, ...
(training-side seeds: the benchmark's held-out paths start at 100000). The chosen gains have the lowest mean
cross-track error among the settings that complete every path and whose turn rate does not chatter (changes sign on
at most ``--max-flips`` of the steps, default one in five); the report lists the best settings and the chosen one.
Every gain of the grid is positive, so that the residual mode, which multiplies the gains, can adjust each one.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np
from measurement import machine_line, publish

from sb3_pgx.envs import FixedGainsPolicy, PathFollowingPIDEnv, PIDGains

#: every gain > 0, so that ``action_mode="residual"`` (multiplicative residuals) can scale each of them
GRID = {
    "kp": (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0),
    "ki": (0.1, 0.3, 0.6),
    "kd": (0.05, 0.1, 0.3),
    "epsilon": (0.05, 0.1, 0.2),
}


def score(env: PathFollowingPIDEnv, gains: PIDGains, seeds: range) -> dict[str, float]:
    """Completion, mean cross-track error (m) and the share of steps whose turn rate flips sign, over ``seeds``."""
    policy = FixedGainsPolicy(env.gain_ranges, gains)
    errors, flips, steps, done = [], 0, 0, 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        previous, finished = 0.0, False
        while not finished:
            obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
            errors.append(info["cross_track_error"])
            flips += int(previous * info["turn_rate"] < 0)
            previous, steps = info["turn_rate"], steps + 1
            finished = terminated or truncated
        done += int(info["is_success"])
    return {"completion": done / len(seeds), "mean_error": float(np.mean(errors)), "flips": flips / steps}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", choices=("kinematic", "mujoco"), default="mujoco")
    parser.add_argument("--n-paths", type=int, default=10)
    parser.add_argument("--max-flips", type=float, default=0.2)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    env = PathFollowingPIDEnv(robot=args.robot, kp_range=(0.0, 10.0), kd_range=(0.0, 1.0))
    seeds = range(args.n_paths)
    started, results = time.process_time(), []
    settings = list(itertools.product(*GRID.values()))
    for i, values in enumerate(settings):
        gains = PIDGains(*values)
        results.append((gains, score(env, gains, seeds)))
        if (i + 1) % 20 == 0:
            print(f"{i + 1}/{len(settings)} settings", file=sys.stderr, flush=True)
    usable = [(g, s) for g, s in results if s["completion"] == 1.0 and s["flips"] <= args.max_flips]
    usable.sort(key=lambda item: item[1]["mean_error"])
    if not usable:
        print("no setting completes every path without chattering", file=sys.stderr)
        return 1
    chosen = usable[0][0]
    lines = [
        f"# PID gains for the {args.robot} robot",
        "",
        f"Grid {' × '.join(f'{k} {list(v)}' for k, v in GRID.items())} ({len(settings)} settings), each on "
        f"{args.n_paths} paths (reset seeds 0–{args.n_paths - 1}); kept: every path completed and the turn rate "
        f"changing sign on at most {args.max_flips:.0%} of the steps ({len(usable)} settings).",
        "",
        "| K_p | K_i | K_d | ε (m) | mean cross-track error (cm) | ω sign changes |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for gains, s in usable[:8]:
        values = f"| {gains.kp:g} | {gains.ki:g} | {gains.kd:g} | {gains.epsilon:g} |"
        lines.append(f"{values} {100 * s['mean_error']:.2f} | {s['flips']:.0%} |")
    lines += [
        "",
        f"Chosen: `PIDGains(kp={chosen.kp:g}, ki={chosen.ki:g}, kd={chosen.kd:g}, epsilon={chosen.epsilon:g})`.",
        "",
        machine_line(f"{time.process_time() - started:.0f} CPU-s"),
    ]
    return publish(lines, "tune_pid_gains.py", argv, args.out)


if __name__ == "__main__":
    sys.exit(main())
