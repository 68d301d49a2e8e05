"""The K-fold benchmark's tables beside the K-fold baseline paper's, from the run records of study ``kfold``.

    python -m benchmarks report kfold          # or: python benchmarks/kfold_tables.py --out benchmarks/results

For each of the K-fold paper's three tables (TRPO Method 1, TRPO Method 2, TNPG Method 2) and our KFoldPPO grid: the final
evaluation return (deterministic policy, mean over the evaluation episodes) at the end of each run, mean ± std over
seeds, for K = 1, 2, 4 on Walker2d / Hopper / HalfCheetah, the paper's numbers beside ours, the K with the highest
mean − std in bold (the paper's criterion), the CPU time of K = 2 and 4 relative to K = 1, the share of updates that
fell back to contiguous pieces, and learning curves.
Cells fill in as runs finish, so a partial grid gives partial tables.
Written: ``<out>/kfold.md`` and ``<out>/kfold_<table>_<env>.png``.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import grid
import gymnasium as gym
import numpy as np
import records
from report import SNIPPETS, AlgoSummary, RunResult, fmt_mean_std, load_runs, summarize
from study import load_study

from sb3_pgx.plotting import plot_learning_curves

KS = (1, 2, 4)
SEEDS = (0, 1, 2)  # the K-fold studies'
TASKS = {"Walker": "Walker2d-v5", "Hopper": "Hopper-v5", "Cheetah": "HalfCheetah-v5"}


@dataclass(frozen=True)
class Table:
    algo: str  # label prefix of the K-fold studies' variants: trpo, npg, ppo
    method: str  # m1 (parameter averaging) or m2 (gradient averaging); K = 1 is the same run for both
    title: str
    paper: str | None  # the key of its numbers in the study's references (the K-fold baseline paper's table)
    grid: str | None = None  # the grid holding its runs; None: the one named on the command line (kfold)
    tag: str = ""  # tells two tables of the same algorithm and method apart (file names of the curves)
    k1_grid: str | None = None  # the grid of its K = 1 runs when they are another table's (default: grid's)

    @property
    def short(self) -> str:
        """The table's name in the report's headline."""
        names = {"trpo": "TRPO", "npg": "TNPG", "ppo": "KFoldPPO"}
        method = {"m1": "Method 1", "m2": "Method 2"}[self.method]
        tag = {"rllab": ", rllab's step rule", "critic": ", value-head critics", "8x512": ", 8 x 512 steps"}.get(self.tag, "")
        return f"{names[self.algo]} {method}{tag}"

    @property
    def key(self) -> str:
        return f"{self.algo}_{self.method}" + (f"_{self.tag}" if self.tag else "")

    @property
    def labels(self) -> dict[int, str]:
        """K -> run label (variant) of the K-fold studies."""
        return {k: f"{self.algo}_k1" if k == 1 else f"{self.algo}_{self.method}_k{k}" for k in KS}


TABLES = (
    Table(
        "trpo",
        "m1",
        "Method 1 (parameter averaging) with TRPO and data size of 50,000",
        "trpo_m1",
    ),
    Table(
        "trpo",
        "m2",
        "Method 2 (gradient averaging) with TRPO and data size of 50,000",
        "trpo_m2",
    ),
    Table(
        "npg",
        "m2",
        "Method 2 with TNPG and data size of 5,000",
        "npg_m2",
    ),
    Table(
        "npg",
        "m2",
        "Method 2 with TNPG and data size of 5,000, rllab's step rule (a step that does not improve the surrogate or"
        " reaches KL 0.01 is undone; CG damping 1e-5)",
        "npg_m2",
        grid="kfold_npg_rllab",
        tag="rllab",
    ),
    Table(
        "ppo",
        "m2",
        "Method 2 with KFoldPPO and our settings (hyperparams/ppo_kfold.yml, 8 envs x 64 steps; not in the paper)",
        None,
        grid="kfold_ppo",
    ),
    Table(
        "ppo",
        "m2",
        "Method 2 with KFoldPPO, fold critics trained like the value head (its layers, epochs, learning rate and"
        " minibatch size; 8 envs x 64 steps; K = 1: the runs above)",
        None,
        grid="kfold_ppo_critic",
        tag="critic",
        k1_grid="kfold_ppo",
    ),
    Table(
        "ppo",
        "m2",
        "Method 2 with KFoldPPO, 8 envs x 512 steps (the first PPO grid: 8x the entry's steps per update)",
        None,
        tag="8x512",
    ),
)


MIN_SEEDS = 2  # a cell with fewer seeds has no spread: it is shown but neither bolded nor judged


def lower_bound(values: np.ndarray) -> float | None:
    """mean − std (population std, as in the cells) of the seeds' final returns; None below MIN_SEEDS seeds."""
    return float(values.mean() - values.std()) if len(values) >= MIN_SEEDS else None


def bold_best(cells: list[str], bounds: list[float | None]) -> list[str]:
    """Bold the cell with the highest mean − std (only when at least two cells can be compared)."""
    filled = [b for b in bounds if b is not None]
    if len(filled) < 2:
        return cells
    best = bounds.index(max(filled))
    return [f"**{cell}**" if i == best else cell for i, cell in enumerate(cells)]


def run_seconds(run: RunResult) -> float | None:
    """CPU seconds of a run (independent of what shared the cores), wall-clock seconds for older runs."""
    value = run.record.get("cpu_seconds") or run.record.get("wall_seconds")
    return float(value) if value else None


def mean_seconds(summary: AlgoSummary | None) -> float | None:
    """Mean CPU (or wall-clock) seconds of a cell's finished runs."""
    values = [t for run in (summary.runs if summary else []) if (t := run_seconds(run)) is not None]
    return float(np.mean(values)) if values else None


def seconds_ratio(summary: AlgoSummary | None, base: AlgoSummary | None) -> str:
    """Mean CPU (or wall-clock) seconds of ``summary``'s runs over those of ``base``'s, e.g. ``1.25x``."""
    other, reference = mean_seconds(summary), mean_seconds(base)
    return f"{other / reference:.2f}x" if reference and other else "—"


def logged_values(runs: list[RunResult], key: str) -> list[float]:
    """Every value of SB3 logger scalar ``key`` in these runs' records."""
    return [value for run in runs for value in run.record.get("train", {}).get(key, []) if value is not None]


def fallback_rate(runs: list[RunResult]) -> float | None:
    """Fraction of the updates of these runs whose rollout had fewer trajectories than folds (train/fold_fallback)."""
    values = logged_values(runs, "train/fold_fallback")
    return float(np.mean(values)) if values else None


def joint_step_kl(runs: list[RunResult], action_dims: int) -> float | None:
    """Mean joint KL of the accepted TRPO steps of these runs: sb3-contrib logs the KL averaged over the action
    dimensions as well as the states (train/kl_divergence_loss), the joint KL (rllab's measure) is that times the
    number of action dimensions."""
    values = logged_values(runs, "train/kl_divergence_loss")
    return float(np.mean(values)) * action_dims if values else None


def action_dims(env_id: str) -> int:
    """Number of action dimensions of a (Box-action) Gymnasium task."""
    env = gym.make(env_id)
    try:
        return int(np.prod(env.action_space.shape))
    finally:
        env.close()


def step_size_note(by_env: dict[str, dict[str, AlgoSummary]]) -> str:
    """How large the TRPO K = 1 runs' steps were in the joint KL that bounds rllab's (and our TNPG's) steps."""
    measured = []
    for task, env in TASKS.items():
        summary = by_env.get(env, {}).get("trpo_k1")
        if summary is None:
            continue
        kl = joint_step_kl(summary.runs, action_dims(env))
        if kl is not None:
            measured.append(f"{kl:.3f} on {task}")
    found = "; measured in the TRPO K = 1 runs, mean joint KL per step: " + ", ".join(measured) if measured else ""
    return (
        "- Step size: TRPO's target_kl 0.01 is sb3-contrib's, a KL averaged over the action dimensions as well as the"
        " states, so it bounds the joint KL (rllab's measure, and our TNPG's) at act_dim x 0.01" + found + "."
    )


@dataclass(frozen=True)
class Verdict:
    """The paper's claim (K > 1 raises mean − std) judged on our numbers: on how many tasks it held, and how."""

    better: int
    judged: int
    provisional: bool  # fewer than 3 seeds in some cells
    findings: tuple[str, ...]

    def text(self) -> str:
        if not self.judged:
            return f"Not enough runs yet to judge the claim (a cell needs >= {MIN_SEEDS} seeds)."
        return (
            ("Provisional (fewer than 3 seeds in some cells): " if self.provisional else "")
            + f"mean − std higher with K > 1 than with K = 1 on {self.better} of {self.judged} tasks measured. "
            + "; ".join(self.findings)
            + "."
        )

    def count(self) -> str:
        """The headline's form: ``2 of 3`` (``provisional`` noted; ``—`` when nothing could be judged)."""
        if not self.judged:
            return "—"
        return f"{self.better} of {self.judged}" + (
            " (provisional: fewer than 3 seeds in some cells)" if self.provisional else ""
        )


def verdict(lower: dict[str, dict[int, float | None]], seeds: dict[str, dict[int, int]]) -> Verdict:
    """The paper's claim on our numbers, with the K and seeds used for each task."""
    findings, judged, better = [], 0, 0
    for task, bounds in lower.items():
        base = bounds[1]
        folds = {k: v for k, v in bounds.items() if k > 1 and v is not None}
        if base is None or not folds:
            continue
        judged += 1
        best_k = max(folds, key=lambda k: folds[k])
        better += folds[best_k] > base
        relation = "above" if folds[best_k] > base else "not above"
        n = f"n = {seeds[task][1]}/{seeds[task][best_k]}"
        findings.append(f"{task}: K = {best_k} {relation} K = 1 ({folds[best_k]:.0f} vs {base:.0f}; {n})")
    provisional = any(n < 3 for task in seeds for n in seeds[task].values() if n)
    return Verdict(better, judged, provisional, tuple(findings))


def render_table(
    table: Table, by_env: dict[str, dict[str, AlgoSummary]], paper: dict[str, list[list[float]]] | None, out: Path
) -> tuple[list[str], str]:
    """The markdown of one table: ours beside the paper's, cost ratios, the verdict and the learning curves."""
    header = ["Task", *(f"K = {k} (ours)" for k in KS), *(f"K = {k} / K = 1 CPU time" for k in KS[1:])]
    if paper:
        header += [f"K = {k} (paper)" for k in KS]
    lines = [f"## {table.title}", "", "| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    lower: dict[str, dict[int, float | None]] = {}
    late_lower: dict[str, dict[int, float | None]] = {}  # the same on each run's mean of its last 3 evaluations
    seeds: dict[str, dict[int, int]] = {}
    fold_runs: dict[int, list[RunResult]] = {k: [] for k in KS if k > 1}
    images = []
    for task, env in TASKS.items():
        summaries = {k: by_env.get(env, {}).get(label) for k, label in table.labels.items()}
        finals = {k: s.finals() if s else np.array([]) for k, s in summaries.items()}
        lower[task] = {k: lower_bound(finals[k]) for k in KS}
        late_lower[task] = {k: lower_bound(s.last3() if s else np.array([])) for k, s in summaries.items()}
        seeds[task] = {k: len(finals[k]) for k in KS}
        for k, runs in fold_runs.items():
            summary = summaries[k]
            runs += summary.runs if summary else []
        ours = [f"{fmt_mean_std(finals[k])} (n={len(finals[k])})" if len(finals[k]) else "—" for k in KS]
        row = [
            task,
            *bold_best(ours, [lower[task][k] for k in KS]),
            *(seconds_ratio(summaries[k], summaries[1]) for k in KS[1:]),
        ]
        if paper:
            paper_cells = [f"{m:.1f} ± {s:.1f}" for m, s in paper[task]]
            row += bold_best(paper_cells, [m - s for m, s in paper[task]])
        lines.append("| " + " | ".join(row) + " |")
        curves = {f"K = {k}": [(r.timesteps, r.returns) for r in s.runs] for k, s in summaries.items() if s}
        png = out / f"kfold_{table.key}_{env}.png"
        if plot_learning_curves(curves, f"{env}, {table.key}", png):
            images.append(f"![{env}, {table.key}]({png.name})")
    rates = {k: fallback_rate(runs) for k, runs in fold_runs.items()}
    fallback = ", ".join(f"K = {k}: {rate:.0%}" for k, rate in rates.items() if rate is not None)
    # a single 5-episode evaluation is noisy: the same criterion on the last 3 evaluations shows whether it holds
    final = verdict(lower, seeds)
    notes = [final.text(), "On each run's mean of its last 3 evaluations: " + verdict(late_lower, seeds).text()]
    if fallback:
        notes.append(f"Updates whose rollout held fewer trajectories than folds (contiguous pieces used): {fallback}.")
    return [*lines, "", *notes, "", *images, ""], f"{table.short} {final.count()}"


def finished_runs(table: Table, by_env: dict[str, dict[str, AlgoSummary]]) -> int:
    """Finished runs of this table on disk (every K, task and seed): the seeds its cells would count."""
    summaries = [by_env.get(env, {}).get(label) for env in TASKS.values() for label in table.labels.values()]
    return sum(len(summary.finals()) for summary in summaries if summary)


def table_grid(table: Table, k: int, default_grid: str) -> str:
    """The grid holding a table's runs with K = ``k``."""
    return (table.k1_grid if k == 1 else None) or table.grid or default_grid


def planned_runs(default_grid: str) -> set[tuple[str, grid.RunSpec]]:
    """(grid, run) of every cell the tables plan: K x task x seed each (K = 1 runs may serve two tables)."""
    return {
        (table_grid(table, k, default_grid), grid.RunSpec(label, env, seed))
        for table in TABLES
        for k, label in table.labels.items()
        for env in TASKS.values()
        for seed in SEEDS
    }


def table_summaries(
    table: Table, by_grid: dict[str, dict[str, dict[str, AlgoSummary]]], default_grid: str
) -> dict[str, dict[str, AlgoSummary]]:
    """Task -> label -> summary of the runs a table shows, each K from its own grid."""
    merged: dict[str, dict[str, AlgoSummary]] = {}
    for k, label in table.labels.items():
        for env, summaries in by_grid[table_grid(table, k, default_grid)].items():
            if label in summaries:
                merged.setdefault(env, {})[label] = summaries[label]
    return merged


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--records", type=Path, default=records.RECORDS)
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    parser.add_argument("--name", default="kfold", help="the study (its references hold the paper's numbers)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    references = load_study(args.name).references
    names = list(dict.fromkeys([args.name, *(table_grid(table, k, args.name) for table in TABLES for k in KS)]))
    runs = {name: load_runs(args.records, name)[0] for name in names}
    if not runs[args.name]:
        print(f"no run records in {args.records / args.name}")
        return 1
    by_grid = {name: summarize(grid_runs, reference="") for name, grid_runs in runs.items()}
    by_env = by_grid[args.name]
    complete = {(name, run.spec) for name, grid_runs in runs.items() for run in grid_runs if run.complete}
    planned = planned_runs(args.name)
    n_done, n_runs = len(planned & complete), len(planned)
    sources = ", ".join(f"`{grid.relative_to_repo(args.records / name)}`" for name in names)
    lines = [
        "# K-fold baselines: the K-fold baseline paper's tables rebuilt",
        "",
        f"Built from the run records in {sources} by `benchmarks/kfold_tables.py` (`python -m benchmarks report kfold`);"
        " the paper's numbers from `benchmarks/studies/kfold.yml`.",
        "",
        f"- {n_done} of the tables' {n_runs} runs complete (K x task x 3 seeds each). Each cell: final evaluation"
        " return (deterministic policy, 5 episodes) after 1M steps, mean ± std (population std) over the seeds (n)."
        " Bold: the highest mean − std of the row (the paper's criterion), among cells with >= 2 seeds.",
        "- TRPO with 50,000 steps per iteration makes only 20 updates in 1M steps, and the evaluation at 1M steps runs"
        " during the last rollout, i.e. after 19 updates; TNPG (5,000 per iteration) makes 200.",
        "- Sampling: TRPO and TNPG collect each iteration's batch from 8 envs (8 x 6,250 and 8 x 625 steps;"
        " `benchmarks/conf/kfold/`), KFoldPPO from 8 envs x 64 steps (the entry's 512 per update; the first PPO"
        " grid used 8 x 512).",
        step_size_note(by_env),
        "- The paper's numbers: rllab's MuJoCo tasks of 2016, which are not Gymnasium's -v5 tasks (models, rewards and"
        " episode lengths differ), at a budget the paper does not state: compare the K trends, not the values."
        f" Source: {references['trpo_m1']['source'].split(', table')[0]}.",
        "- CPU time: user + system seconds of a K = 2 or K = 4 run over a K = 1 run (measured by the runner, so it does not"
        " depend on what else shared the cores; wall-clock seconds for runs recorded before the runner measured CPU).",
        "",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    headlines = []
    for table in TABLES:
        paper = references[table.paper] if table.paper else None
        section, headline = render_table(table, table_summaries(table, by_grid, args.name), paper, args.out)
        lines += section
        headlines.append(headline)
    report = args.out / f"{args.name}.md"
    report.write_text("\n".join(lines))
    (args.out / SNIPPETS).mkdir(exist_ok=True)
    headline = "Tasks (of Walker2d-v5, Hopper-v5, HalfCheetah-v5; 1M steps) where a K > 1 has a higher mean − std of"
    headline += " the final return than K = 1, the paper's criterion: " + "; ".join(headlines)
    (args.out / SNIPPETS / f"{args.name}.md").write_text(headline + "\n")
    print(f"wrote {report} ({n_done} complete runs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
