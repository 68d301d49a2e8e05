"""Path-following benchmark, evaluation half: learned path followers against the classical controllers on fixed paths.

    python -m benchmarks run path_following_training   # trains 3 seeds of DDPG, PPO and PPG on both envs
    python benchmarks/path_following.py --out benchmarks/results

Every finished run of the grid (its final model, ``<env>.zip``) and the classical controllers drive the same
``--n-paths`` paths: episode ``i`` is reset with seed ``--first-seed + i`` on every env, which gives the same path and
start pose everywhere. Training resets are seeded from the run seeds (0, 1, 2) by rl-zoo3, so these seeds
(100000 and up) are never training paths. Written: ``<out>/path_following.md`` (completion rate, mean and max
cross-track error, time to finish; mean ± std over training seeds) and ``<out>/path_following.png`` (trajectories of
one model per algorithm and of the controllers on the same paths).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
import yaml

import sb3_pgx  # noqa: F401  (registers the envs and our algorithms' classes)
from sb3_pgx.envs import (
    EpisodeResult,
    FeedbackLinearizedPIDController,
    FixedGainsPolicy,
    PurePursuitController,
    plot_trajectories,
    run_episode,
    summarize,
)
from sb3_pgx.evaluate import load_model

CONTROL_ENV, GAINS_ENV = "PathFollowing-v0", "PathFollowingPID-v0"
METRICS = ("completion_rate", "mean_cross_track", "max_cross_track", "time_to_finish")


def finished_runs(logs: Path) -> list[dict[str, Any]]:
    """The ``done.json`` records of the grid's finished runs, sorted by env, algo, seed."""
    runs = [json.loads(p.read_text()) for p in logs.glob("*/done.json")]
    runs = [r for r in runs if r.get("status") == "done"]
    return sorted(runs, key=lambda r: (r["env"], r["algo"], r["seed"]))


def env_kwargs(run: dict[str, Any]) -> dict[str, Any]:
    """The env keywords the run trained with (rl-zoo3 saves them in ``config.yml``)."""
    config = Path(run["experiment_dir"]) / run["env"] / "config.yml"
    saved = dict(yaml.unsafe_load(config.read_text())) if config.exists() else {}
    return dict(saved.get("env_kwargs") or {})


def evaluate(policy: Any, env: gym.Env, seeds: list[int]) -> list[EpisodeResult]:
    return [run_episode(policy, env, seed=seed) for seed in seeds]


def row(name: str, summaries: list[dict[str, float]]) -> str:
    """A markdown row: mean ± std over the summaries (training seeds) of each metric."""
    cells = []
    for key in METRICS:
        values = np.array([s[key] for s in summaries], dtype=float)
        scale, unit = (100.0, "%") if key == "completion_rate" else (1.0, "")
        mean = np.nanmean(values) * scale if np.isfinite(values).any() else float("nan")
        digits = 0 if unit else 3
        if len(values) > 1:
            cells.append(f"{mean:.{digits}f}{unit} ± {np.nanstd(values) * scale:.{digits}f}")
        else:
            cells.append(f"{mean:.{digits}f}{unit}")
    return f"| {name} | {len(summaries)} | " + " | ".join(cells) + " |"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--logs", type=Path, default=Path("benchmarks/logs/path_following_training"))
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--n-paths", type=int, default=100)
    parser.add_argument("--first-seed", type=int, default=100_000)
    parser.add_argument("--plot-paths", type=int, nargs="+", default=[0, 1, 2], help="episode indices drawn")
    args = parser.parse_args(argv)
    th.set_num_threads(1)

    seeds = [args.first_seed + i for i in range(args.n_paths)]
    runs = finished_runs(args.logs)
    if not runs:
        print(f"no finished runs under {args.logs}", file=sys.stderr)
        return 2

    # learned agents: one summary per training seed; the seed-0 (lowest seed) episodes are kept for the plot
    summaries: dict[tuple[str, str], list[dict[str, float]]] = defaultdict(list)
    drawn: dict[str, dict[str, EpisodeResult]] = defaultdict(dict)
    for run in runs:
        model_path = Path(run["experiment_dir"]) / f"{run['env']}.zip"
        model, _ = load_model(model_path)
        env = gym.make(run["env"], **env_kwargs(run))
        results = evaluate(model, env, seeds)
        summary = summarize(results)
        summaries[(run["env"], run["algo"])].append(summary)
        label = f"{run['algo'].upper()} ({'gains' if run['env'] == GAINS_ENV else 'u, ω'})"
        for i in args.plot_paths:
            drawn[str(i)].setdefault(label, results[i])
        print(f"{run['algo']:>5} {run['env']:<20} s{run['seed']}: " + ", ".join(f"{k} {summary[k]:.3f}" for k in METRICS))

    # classical controllers: deterministic, one summary each
    rich = gym.make(CONTROL_ENV, observation="rich")
    gains_env = gym.make(GAINS_ENV, observation="rich")
    classical = {
        (CONTROL_ENV, "pure pursuit"): (PurePursuitController.for_env(rich), rich),
        (CONTROL_ENV, "PID, hand-tuned gains"): (FeedbackLinearizedPIDController.for_env(rich), rich),
        (GAINS_ENV, "fixed hand-tuned gains"): (FixedGainsPolicy.for_env(gains_env), gains_env),
    }
    for (env_id, name), (policy, env) in classical.items():
        results = evaluate(policy, env, seeds)
        summaries[(env_id, name)].append(summarize(results))
        if env_id == CONTROL_ENV:
            for i in args.plot_paths:
                drawn[str(i)][name] = results[i]
        print(f"{name:>22} {env_id}: " + ", ".join(f"{k} {summaries[(env_id, name)][0][k]:.3f}" for k in METRICS))

    args.out.mkdir(parents=True, exist_ok=True)
    write_report(args, runs, summaries)
    write_plot(args.out / "path_following.png", drawn, seeds, args.plot_paths)
    return 0


def write_report(args: argparse.Namespace, runs: list[dict[str, Any]], summaries: dict) -> None:
    budgets = sorted({(r["algo"], r["env"], r["n_timesteps"]) for r in runs})
    lines = [
        "# Path following: learned agents vs classical controllers",
        "",
        f"- {args.n_paths} fixed evaluation paths: reset seeds {args.first_seed}..{args.first_seed + args.n_paths - 1}"
        " (the same path and start pose on every env; never a training reset).",
        "- Learned agents: final model of each training seed, deterministic actions, bundled hyperparameters "
        "(`hyperparams/{ddpg,ppo,ppg}.yml`), trained by `python -m benchmarks run path_following_training`; "
        "mean ± std over seeds.",
        "- Budgets: " + ", ".join(f"{a} on {e}: {n:,} steps" for a, e, n in budgets) + ".",
        "- Completion: the robot reached the end of the path (no stray beyond the bound, no time-out). Cross-track "
        "error e: distance to the path per step; `max e` is the largest over all paths (mean over seeds of each "
        "seed's largest). Time to finish: mean over completed paths.",
        f"- Command: `python benchmarks/path_following.py --logs {args.logs} --n-paths {args.n_paths}`",
        "",
    ]
    for env_id, title in ((CONTROL_ENV, "Action = (u, ω)"), (GAINS_ENV, "Action = PID gains (K_p, K_i, K_d, ε)")):
        lines += [
            f"## {env_id}: {title}",
            "",
            "| policy | seeds | completed | mean e [m] | max e [m] | time to finish [s] |",
            "|---|---:|---:|---:|---:|---:|",
        ]
        lines += [row(name, values) for (env, name), values in summaries.items() if env == env_id]
        lines.append("")
    lines += ["![trajectories](path_following.png)", ""]
    (args.out / "path_following.md").write_text("\n".join(lines))
    print(f"wrote {args.out / 'path_following.md'}")


def write_plot(path: Path, drawn: dict[str, dict[str, EpisodeResult]], seeds: list[int], indices: list[int]) -> None:
    """Top row: trajectories on each drawn path; bottom row: each policy's cross-track error along it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(indices), figsize=(5.2 * len(indices), 8.5), squeeze=False)
    for column, i in enumerate(indices):
        plot_trajectories(axes[0, column], drawn[str(i)], f"path seed {seeds[i]}")
        ax = axes[1, column]
        for name, result in drawn[str(i)].items():
            t = np.linspace(0.0, result.duration, len(result.cross_track))
            ax.plot(t, 100 * result.cross_track, lw=1.1, label=f"{name} ({100 * result.mean_cross_track:.1f} cm)")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("cross-track error [cm]")
        ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


if __name__ == "__main__":
    sys.exit(main())
