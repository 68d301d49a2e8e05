"""Pick each bundled K-fold entry's K and method from the run records of the K-fold studies.

    python -m benchmarks report kfold_check    # or: python benchmarks/kfold_pick.py --name kfold_check kfold:npg

A name ``<study>:<algo>[,<algo>...]`` takes only those algorithms' runs of that study (``kfold:npg``: the TNPG runs
of the paper-table study, whose hyperparameter file the MuJoCo entries of ``npg_kfold`` use). K and the fold
aggregation of a run are read from the configuration it trained with.
Beside each variant: its CPU time over K = 1's, and the share of its updates that had fewer trajectories than folds
(``train/fold_fallback``: contiguous folds instead).

For every task and algorithm (label prefix ``ppo``, ``trpo``, ``npg``), the variants of the grid (``k1``, ``m2_k2``,
``m2_k4``, ``m1_k2``, ...) are ranked by mean − std over seeds of each run's mean of its last 3 evaluations (the
paper's criterion, on a less noisy measure than the single final evaluation). The pick is the best variant with
K > 1, since the entry is a K-fold entry; K = 1 (the base algorithm) is shown beside it, and whether it did better.
When a table's runs trained with settings that its hyperparameter file's entry no longer has (the entry was changed
after the grid ran), the table says which keys differ: its rows describe the runs, not the current entry.
Written: ``<out>/kfold_tuning.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import records
import yaml
from grid import REPO
from kfold_tables import fallback_rate, lower_bound, seconds_ratio
from report import AlgoSummary, RunResult, fmt_mean_std, load_runs, summarize

FOLD_KEYS = {"n_folds", "fold_aggregation"}  # what a variant of a K-fold study sets


def describe_run(run: RunResult) -> tuple[str, int, str]:
    """(algorithm, K, fold_aggregation) of a run, from the configuration it trained with (``-`` for K = 1)."""
    algo = str(run.record["zoo_algo"]).removesuffix("_kfold")
    k = int(run.record["config"].get("n_folds", 1))
    return algo, k, str(run.record["config"].get("fold_aggregation", "gradient")) if k > 1 else "-"


def describe_summary(summary: AlgoSummary) -> tuple[str, int, str]:
    """(algorithm, K, fold_aggregation) of a label's runs (all alike: a study's label is one configuration)."""
    return describe_run((summary.runs or summary.incomplete)[0])


def bounds(summaries: dict[str, AlgoSummary]) -> dict[str, float]:
    """mean − std of the last-3-evaluation means of each label with >= 2 seeds."""
    return {label: bound for label, summary in summaries.items() if (bound := lower_bound(summary.last3())) is not None}


def pick(scored: dict[str, float], ks: dict[str, int]) -> str | None:
    """The K > 1 label with the highest score (mean − std), the smaller K (the cheaper) on a tie; None when no K > 1
    label has a score."""
    candidates = [label for label in scored if ks[label] > 1]
    return max(candidates, key=lambda label: (scored[label], -ks[label])) if candidates else None


def table(env: str, algo: str, summaries: dict[str, AlgoSummary]) -> list[str]:
    scored = bounds(summaries)
    described = {label: describe_summary(summary) for label, summary in summaries.items()}
    chosen = pick(scored, {label: k for label, (_, k, _) in described.items()})
    base = next((label for label, (_, k, _) in described.items() if k == 1), None)
    lines = [f"### {algo} on {env}", "", f"Hyperparameters: {hyperparameter_files(summaries)}.", ""]
    extra = sorted({overrides(run.record) for summary in summaries.values() for run in summary.runs} - {""})
    if extra:
        lines += [f"Overrides of the entry: {'; '.join(f'`{o}`' for o in extra)}.", ""]
    changed = entry_changes(env, summaries)
    if changed:
        lines += [f"The entry has changed since these runs ({'; '.join(changed)}): the rows are the runs' settings.", ""]
    lines += [
        "| variant | K | fold_aggregation | seeds | last 3 evals | mean − std | CPU time vs K = 1 | fold fallback | |",
        "|---|---:|---|---:|---:|---:|---:|---:|---|",
    ]
    for label, summary in sorted(summaries.items(), key=lambda item: described[item[0]][1:]):
        _, k, method = described[label]
        values = summary.last3()
        if not len(values):
            lines.append(f"| {label} | {k} | {method} | 0 | — | — | — | — | |")
            continue
        mark = "**picked**" if label == chosen else ""
        bound_text = f"{scored[label]:.1f}" if label in scored else "—"
        cpu = seconds_ratio(summary, summaries.get(base) if base else None)
        fallback = fallback_rate(summary.runs) if k > 1 else None
        fallback_text = f"{fallback:.0%}" if fallback is not None else "—"
        lines.append(
            f"| {label} | {k} | {method} | {len(values)} | {fmt_mean_std(values)} | {bound_text} | {cpu} "
            f"| {fallback_text} | {mark} |"
        )
    if chosen is not None and base is not None and base in scored:
        chosen_bound, base_bound = scored[chosen], scored[base]
        relation = "above" if chosen_bound > base_bound else "below" if chosen_bound < base_bound else "equal to"
        lines += ["", f"Picked {chosen}: mean − std {chosen_bound:.1f}, {relation} K = 1's {base_bound:.1f}."]
    return [*lines, ""]


def hyperparameter_files(summaries: dict[str, AlgoSummary]) -> str:
    """The hyperparameter files that these runs trained from, relative to the repo."""
    files = {run.record.get("hyperparams_file") or "rl-zoo3 default" for s in summaries.values() for run in s.runs}
    return ", ".join(f"`{path}`" for path in sorted(files))


def entry_changes(env: str, summaries: dict[str, AlgoSummary]) -> list[str]:
    """``key: <value in the runs> -> <value now>`` for each hyperparameter where the configuration a run trained
    with differs from the current entry of the file it trained from (keys set on the command line are the run's
    own; a file that no longer exists is skipped)."""
    changes: set[str] = set()
    entries: dict[Path, dict] = {}  # file -> its entry for env, read once
    for summary in summaries.values():
        for run in summary.runs:
            recorded, trained = run.record.get("hyperparams_file"), run.record.get("config") or {}
            path = REPO / recorded if recorded else None
            if path is None or not trained or not path.is_file():
                continue
            if path not in entries:
                entries[path] = (yaml.safe_load(path.read_text()) or {}).get(env, {})
            current = entries[path]
            own = {param_key(param) for param in run.record.get("params", [])}
            for key in (set(trained) | set(current)) - own:
                if trained.get(key) != current.get(key):
                    changes.add(f"`{key}`: {trained.get(key, 'unset')} -> {current.get(key, 'unset')}")
    return sorted(changes)


def param_key(param: str) -> str:
    """The hyperparameter that a ``--params`` item ``KEY:VALUE`` sets."""
    return param.split(":", 1)[0]


def overrides(record: dict) -> str:
    """A run's hyperparameter overrides other than the K-fold keywords that its label sets."""
    return " ".join(param for param in record.get("params", []) if param_key(param) not in FOLD_KEYS)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--records", type=Path, default=records.RECORDS)
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    parser.add_argument("--name", nargs="+", default=["kfold_check"], help="studies, or STUDY:ALGO[,ALGO...]")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    lines = [
        "# K-fold entries: K and method per task",
        "",
        "From the run records of the K-fold studies by `benchmarks/kfold_pick.py` (`python -m benchmarks report"
        " kfold_check`). Each row: each run's mean of its last 3 evaluations (deterministic, 5 episodes each),"
        " mean ± std (population) over seeds. Picked: the K > 1 variant with the highest mean − std (the smaller K on a"
        " tie); `hyperparams/<algo>_kfold.yml` says which pick it uses.",
        "",
    ]
    for name in args.name:
        name, _, only = name.partition(":")
        runs = [run for run in load_runs(args.records, name)[0] if run.complete]
        if only:
            runs = [run for run in runs if describe_run(run)[0] in only.split(",")]
        if not runs:
            print(f"no run records in {args.records / name}{f' for {only}' if only else ''}")
            return 1
        lines += [f"## Study `{name}`", ""]
        for env, summaries in summarize(runs, reference="").items():
            by_algo: dict[str, dict[str, AlgoSummary]] = {}
            for label, summary in summaries.items():
                by_algo.setdefault(describe_summary(summary)[0], {})[label] = summary
            for algo, algo_summaries in by_algo.items():
                lines += table(env, algo, algo_summaries)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "kfold_tuning.md").write_text("\n".join(lines))
    print(f"wrote {args.out / 'kfold_tuning.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
