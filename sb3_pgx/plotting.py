"""Learning curves: ``python -m sb3_pgx plot`` and the plots of ``benchmarks/report.py``.

Curves are the deterministic evaluations rl-zoo3's EvalCallback writes (``evaluations.npz``) in every run folder
``<logs>/<algo>/<env>_<id>/``; runs of the same (algo, env) are seeds, drawn as mean ± std.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

Curve = tuple[np.ndarray, np.ndarray]  # (timesteps, mean evaluation return)


def fmt_steps(steps: float) -> str:
    """``950``, ``412k``, ``1.25M``."""
    if steps >= 1e6:
        return f"{steps / 1e6:.3g}M"
    if steps >= 1e3:
        return f"{steps / 1e3:.3g}k"
    return f"{steps:.0f}"


def load_curve(path: Path) -> Curve | None:
    """(timesteps, mean return per evaluation) of one ``evaluations.npz``; None if empty or unreadable."""
    try:
        with np.load(path) as data:
            timesteps = np.asarray(data["timesteps"], dtype=np.int64)
            results = np.asarray(data["results"], dtype=float)
    except (OSError, KeyError, ValueError):
        return None
    if len(timesteps) == 0:
        return None
    return timesteps, results.reshape(len(timesteps), -1).mean(axis=1)


def find_runs(folder: Path) -> dict[tuple[str, str], list[Curve]]:
    """Every run below ``folder`` with evaluations, grouped by (algo, env) from its ``<algo>/<env>_<id>`` folder."""
    runs: dict[tuple[str, str], list[Curve]] = {}
    for npz in sorted(folder.rglob("evaluations.npz")):
        run_dir = npz.parent
        env = run_dir.name.rsplit("_", 1)[0]
        curve = load_curve(npz)
        if curve is not None:
            runs.setdefault((run_dir.parent.name, env), []).append(curve)
    return runs


def align_curves(curves: Sequence[Curve]) -> tuple[np.ndarray, np.ndarray]:
    """Curves on common timesteps: (timesteps, returns of shape (n_runs, n_timesteps)).

    Runs normally share their evaluation timesteps; otherwise they are linearly interpolated on the union of
    timesteps, up to the end of the shortest run.
    """
    end = min(steps[-1] for steps, _ in curves)
    common = np.unique(np.concatenate([steps[steps <= end] for steps, _ in curves]))
    return common, np.stack([np.interp(common, steps, returns) for steps, returns in curves])


def plot_learning_curves(
    groups: Mapping[str, Sequence[Curve]], title: str, path: Path, threshold: float | None = None
) -> bool:
    """One line per group (mean ± std band over its runs) to a PNG; False if there is nothing to plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    groups = {label: curves for label, curves in groups.items() if curves}
    if not groups:
        return False
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, curves in groups.items():
        steps, returns = align_curves(curves)
        mean, std = returns.mean(axis=0), returns.std(axis=0)
        (line,) = ax.plot(steps, mean, label=f"{label} ({len(curves)} seeds)")
        ax.fill_between(steps, mean - std, mean + std, color=line.get_color(), alpha=0.2, linewidth=0)
    if threshold is not None:
        ax.axhline(threshold, color="grey", linestyle="--", linewidth=1, label=f"threshold {threshold:g}")
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: fmt_steps(x) if x > 0 else "0"))
    ax.set_xlabel("environment steps")
    ax.set_ylabel("evaluation return (deterministic)")
    ax.set_title(f"{title}: mean ± std over seeds")
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sb3_pgx plot", description=__doc__)
    parser.add_argument("-f", "--folder", type=Path, default=Path("logs"), help="rl-zoo3 log folder (or benchmark logs)")
    parser.add_argument("--algos", nargs="+", default=None, help="only these algorithms (default: all found)")
    parser.add_argument("--envs", nargs="+", default=None, help="only these envs (default: all found)")
    parser.add_argument("-o", "--out", type=Path, default=Path("curves"), help="output folder for <env>.png")
    parser.add_argument("--threshold", type=float, default=None, help="draw a horizontal line at this return")
    args = parser.parse_args(argv)
    runs = find_runs(args.folder)
    envs = sorted({env for _, env in runs if args.envs is None or env in args.envs})
    written = 0
    for env in envs:
        groups = {algo: curves for (algo, e), curves in sorted(runs.items()) if e == env}
        groups = {algo: c for algo, c in groups.items() if args.algos is None or algo in args.algos}
        if plot_learning_curves(groups, env, args.out / f"{env}.png", args.threshold):
            print(f"wrote {args.out / f'{env}.png'} ({', '.join(f'{a}: {len(c)} runs' for a, c in groups.items())})")
            written += 1
    if not written:
        print(f"sb3_pgx plot: no evaluations.npz found below {args.folder} for the chosen algos/envs")
        return 1
    return 0
