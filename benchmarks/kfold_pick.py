"""Pick each bundled K-fold entry's K and method from a ``benchmarks/kfold_check.sh`` grid (issue 5).

    python benchmarks/kfold_pick.py --name kfold_check kfold_check_critic

For every task and algorithm (label prefix ``ppo``, ``trpo``, ``npg``), the variants of the grid (``k1``, ``m2_k2``,
``m2_k4``, ``m1_k2``, ...) are ranked by mean − std over seeds of each run's mean of its last 3 evaluations (the
paper's criterion, on a less noisy measure than the single final evaluation). The pick is the best variant with
K > 1, since the entry is a K-fold entry; K = 1 (the base algorithm) is shown beside it, and whether it did better.
Written: ``<out>/kfold_tuning.md``.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from kfold_tables import lower_bound
from report import AlgoSummary, discover_runs, fmt_mean_std, load_run, summarize

LABEL = re.compile(r"^(?P<algo>[a-z]+)_(?:k1|m(?P<method>[12])_k(?P<k>\d+))$")
METHODS = {"1": "parameters", "2": "gradient"}


def describe(label: str) -> tuple[str, int, str]:
    """(algo, K, fold_aggregation) of a kfold_check label such as ``trpo_m2_k4``."""
    match = LABEL.match(label)
    if match is None:
        raise ValueError(f"not a kfold_check label: {label!r}")
    if match["k"] is None:
        return match["algo"], 1, "-"
    return match["algo"], int(match["k"]), METHODS[match["method"]]


def pick(summaries: dict[str, AlgoSummary]) -> str | None:
    """The K > 1 label with the highest mean − std of the last-3-evaluation means, the smaller K (the cheaper) on a
    tie; None when no K > 1 label has 2 seeds."""
    scored = {
        label: bound
        for label, summary in summaries.items()
        if describe(label)[1] > 1 and (bound := lower_bound(summary.last3())) is not None
    }
    return max(scored, key=lambda label: (scored[label], -describe(label)[1])) if scored else None


def table(env: str, algo: str, summaries: dict[str, AlgoSummary]) -> list[str]:
    chosen = pick(summaries)
    lines = [f"### {algo} on {env}", "", "| variant | K | fold_aggregation | seeds | last 3 evals | mean − std | |"]
    lines.append("|---|---:|---|---:|---:|---:|---|")
    for label, summary in sorted(summaries.items(), key=lambda item: describe(item[0])[1:]):
        _, k, method = describe(label)
        values = summary.last3()
        if not len(values):
            lines.append(f"| {label} | {k} | {method} | 0 | — | — | |")
            continue
        bound = lower_bound(values)
        mark = "**picked**" if label == chosen else ""
        bound_text = f"{bound:.1f}" if bound is not None else "—"
        lines.append(f"| {label} | {k} | {method} | {len(values)} | {fmt_mean_std(values)} | {bound_text} | {mark} |")
    base = summaries.get(f"{algo}_k1")
    if chosen is not None and base is not None and (base_bound := lower_bound(base.last3())) is not None:
        chosen_bound = lower_bound(summaries[chosen].last3())
        assert chosen_bound is not None  # pick() only returns labels with a bound
        relation = "above" if chosen_bound > base_bound else "below" if chosen_bound < base_bound else "equal to"
        lines += ["", f"Picked {chosen}: mean − std {chosen_bound:.1f}, {relation} K = 1's {base_bound:.1f}."]
    return [*lines, ""]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--logs", type=Path, default=Path(__file__).resolve().parent / "logs")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    parser.add_argument("--name", nargs="+", default=["kfold_check"], help="grid names (kfold_check.sh's GRID)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    lines = [
        "# K-fold entries: K and method per task",
        "",
        "From `benchmarks/kfold_check.sh` grids by `benchmarks/kfold_pick.py`. Each row: each run's mean of its last 3"
        " evaluations (deterministic, 5 episodes each), mean ± std (population) over seeds. Picked: the K > 1 variant"
        " with the highest mean − std (the smaller K on a tie); `hyperparams/<algo>_kfold.yml` says which pick it uses.",
        "",
    ]
    for name in args.name:
        folder = args.logs / name
        runs = [load_run(folder, spec) for spec in discover_runs(folder)]
        if not runs:
            print(f"no runs found in {folder}")
            return 1
        overrides = sorted({" ".join(run.record.get("params", [])[2:]) for run in runs} - {""})
        lines += [f"## Grid `{name}`", ""]
        if overrides:
            lines += [f"Overrides of the entries: {'; '.join(f'`{o}`' for o in overrides)}.", ""]
        for env, summaries in summarize(runs, reference="").items():
            by_algo: dict[str, dict[str, AlgoSummary]] = {}
            for label, summary in summaries.items():
                by_algo.setdefault(describe(label)[0], {})[label] = summary
            for algo, algo_summaries in by_algo.items():
                lines += table(env, algo, algo_summaries)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "kfold_tuning.md").write_text("\n".join(lines))
    print(f"wrote {args.out / 'kfold_tuning.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
