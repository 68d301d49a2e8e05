"""The K-fold benchmark's tables (issue 5) beside seed 002's, from the runs of ``benchmarks/kfold.sh``.

    python benchmarks/kfold_tables.py --logs benchmarks/logs --out benchmarks/results

For each of the seed's three tables (TRPO Method 1, TRPO Method 2, TNPG Method 2) and our KFoldPPO grid: the final
evaluation return (deterministic policy, mean over the evaluation episodes) at the end of each run, mean ± std over
seeds, for K = 1, 2, 4 on Walker2d / Hopper / HalfCheetah, the seed's numbers beside ours, the K with the highest
mean − std in bold (the paper's criterion), the wall-clock time of K = 2 and 4 relative to K = 1, and learning curves.
Cells fill in as runs finish, so a partial grid gives partial tables.
Written: ``<out>/kfold.md`` and ``<out>/kfold_<table>_<env>.png``.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np
from report import AlgoSummary, discover_runs, fmt_mean_std, load_run, summarize

from sb3_pgx.plotting import plot_learning_curves

KS = (1, 2, 4)
TASKS = {"Walker": "Walker2d-v5", "Hopper": "Hopper-v5", "Cheetah": "HalfCheetah-v5"}


@dataclass(frozen=True)
class Table:
    key: str
    title: str
    labels: dict[int, str]  # K -> run label of benchmarks/kfold.sh
    seed: dict[str, tuple[tuple[float, float], ...]] | None  # task -> (mean, std) for K = 1, 2, 4 (seed 002)


TABLES = (
    Table(
        "trpo_m1",
        "Method 1 (parameter averaging) with TRPO and data size of 50,000",
        {1: "trpo_k1", 2: "trpo_m1_k2", 4: "trpo_m1_k4"},
        {
            "Walker": ((911.0, 681.0), (1015.7, 327.3), (938.7, 462.1)),
            "Hopper": ((727.7, 242.6), (723.7, 190.5), (721.4, 149.5)),
            "Cheetah": ((1595.1, 404.4), (1528.5, 406.6), (1383.8, 356.1)),
        },
    ),
    Table(
        "trpo_m2",
        "Method 2 (gradient averaging) with TRPO and data size of 50,000",
        {1: "trpo_k1", 2: "trpo_m2_k2", 4: "trpo_m2_k4"},
        {
            "Walker": ((911.0, 681.0), (1035.0, 491.1), (1092.8, 401.2)),
            "Hopper": ((727.7, 242.6), (786.0, 171.1), (847.7, 274.0)),
            "Cheetah": ((1595.1, 404.4), (1664.1, 337.1), (1676.1, 333.4)),
        },
    ),
    Table(
        "npg_m2",
        "Method 2 with TNPG and data size of 5,000",
        {1: "npg_k1", 2: "npg_m2_k2", 4: "npg_m2_k4"},
        {
            "Walker": ((299.4, 154.0), (316.6, 164.6), (336.7, 91.9)),
            "Hopper": ((331.4, 42.6), (317.3, 29.5), (344.7, 31.9)),
            "Cheetah": ((609.5, 215.3), (445.9, 228.8), (445.9, 181.9)),
        },
    ),
    Table(
        "ppo_m2",
        "Method 2 with KFoldPPO and our settings (hyperparams/ppo_kfold.yml; not in the seed)",
        {1: "ppo_k1", 2: "ppo_m2_k2", 4: "ppo_m2_k4"},
        None,
    ),
)


def lower_bound(values: np.ndarray) -> float | None:
    """mean − std (population std, as in the cells) of the seeds' final returns; None without runs."""
    return float(values.mean() - values.std()) if len(values) else None


def bold_best(cells: list[str], bounds: list[float | None]) -> list[str]:
    """Bold the cell with the highest mean − std (only when at least two cells are filled)."""
    filled = [b for b in bounds if b is not None]
    if len(filled) < 2:
        return cells
    best = bounds.index(max(filled))
    return [f"**{cell}**" if i == best else cell for i, cell in enumerate(cells)]


def wall_ratio(summaries: dict[int, AlgoSummary | None], k: int) -> str:
    """Mean wall-clock seconds of K = k runs over those of K = 1 runs."""

    def seconds(summary: AlgoSummary | None) -> float | None:
        values = [
            float(run.record["wall_seconds"]) for run in (summary.runs if summary else []) if run.record.get("wall_seconds")
        ]
        return float(np.mean(values)) if values else None

    base, other = seconds(summaries[1]), seconds(summaries[k])
    return f"{other / base:.2f}x" if base and other else "—"


def verdict(lower: dict[str, dict[int, float | None]]) -> str:
    """Plain statement of the paper's claim (K > 1 raises mean − std) on our numbers."""
    better, judged = [], 0
    for task, bounds in lower.items():
        base, folds = bounds[1], [v for k, v in bounds.items() if k > 1 and v is not None]
        if base is None or not folds:
            continue
        judged += 1
        if max(folds) > base:
            better.append(task)
    if not judged:
        return "Not enough runs yet to judge the claim."
    return f"Higher mean − std with K > 1 than with K = 1 on {len(better)} of {judged} tasks measured" + (
        f" ({', '.join(better)})." if better else "."
    )


def render_table(table: Table, by_env: dict[str, dict[str, AlgoSummary]], out: Path) -> list[str]:
    """The markdown of one table: ours beside the seed's, time ratios, the verdict and the learning curves."""
    header = ["Task", *(f"K = {k} (ours)" for k in KS), "K = 2 / K = 1 time", "K = 4 / K = 1 time"]
    if table.seed:
        header += [f"K = {k} (seed)" for k in KS]
    lines = [f"## {table.title}", "", "| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    lower: dict[str, dict[int, float | None]] = {}
    images = []
    for task, env in TASKS.items():
        summaries = {k: by_env.get(env, {}).get(label) for k, label in table.labels.items()}
        finals = {k: s.finals() if s else np.array([]) for k, s in summaries.items()}
        lower[task] = {k: lower_bound(finals[k]) for k in KS}
        ours = [f"{fmt_mean_std(finals[k])} (n={len(finals[k])})" if len(finals[k]) else "—" for k in KS]
        row = [task, *bold_best(ours, [lower[task][k] for k in KS]), wall_ratio(summaries, 2), wall_ratio(summaries, 4)]
        if table.seed:
            seed_cells = [f"{m:.1f} ± {s:.1f}" for m, s in table.seed[task]]
            row += bold_best(seed_cells, [m - s for m, s in table.seed[task]])
        lines.append("| " + " | ".join(row) + " |")
        curves = {f"K = {k}": [(r.timesteps, r.returns) for r in s.runs] for k, s in summaries.items() if s}
        png = out / f"kfold_{table.key}_{env}.png"
        if plot_learning_curves(curves, f"{env}, {table.key}", png):
            images.append(f"![{env}, {table.key}]({png.name})")
    return [*lines, "", verdict(lower), "", *images, ""]


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--logs", type=Path, default=Path(__file__).resolve().parent / "logs")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    parser.add_argument("--name", default="kfold", help="grid name (benchmarks/kfold.sh: kfold)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    folder = args.logs / args.name
    runs = [load_run(folder, spec) for spec in discover_runs(folder)]
    if not runs:
        print(f"no runs found in {folder}")
        return 1
    by_env = summarize(runs, reference="")
    n_done = sum(run.complete for run in runs)
    lines = [
        "# K-fold baselines: seed 002's tables rebuilt",
        "",
        f"Generated {datetime.now().astimezone().isoformat(timespec='seconds')} from `{folder}` by "
        "`benchmarks/kfold_tables.py`; runs by `benchmarks/kfold.sh`.",
        "",
        f"- {n_done} of {len(runs)} runs complete. Each cell: final evaluation return (deterministic policy, 5 episodes)"
        " after 1M steps, mean ± std over the seeds (n). Bold: the highest mean − std of the row (the paper's criterion).",
        "- Seed's numbers: rllab's MuJoCo tasks of 2016, which are not Gymnasium's -v5 tasks (models, rewards and"
        " episode lengths differ), at a budget the seed does not state: compare the K trends, not the values.",
        "- Time: wall-clock seconds of a K = 2 or K = 4 run over a K = 1 run (2 runs shared 2 cores).",
        "",
    ]
    for table in TABLES:
        lines += render_table(table, by_env, args.out)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{args.name}.md").write_text("\n".join(lines))
    print(f"wrote {args.out / f'{args.name}.md'} ({n_done} complete runs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
