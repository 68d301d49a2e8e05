"""``python -m benchmarks list | run STUDY | report STUDY``: the benchmark studies of ``benchmarks/studies/``.

    python -m benchmarks list                      # every study: runs, how many are done, its report
    python -m benchmarks run ppg_lunarlander       # run or resume it (2 runs at a time, one torch thread each)
    python -m benchmarks run ppg_lunarlander --dry-run
    python -m benchmarks report ppg_lunarlander    # benchmarks/results/ppg_lunarlander.md and its plots

``run`` and ``report`` call ``benchmarks/run.py`` and the study's report script with the arguments the study file
implies, so a study runs exactly as its runner command would.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCHMARKS))  # the scripts import one another (grid, run, report) as top-level modules

import grid  # noqa: E402
from study import StudyError, load_study, study_names  # noqa: E402

LOGS = BENCHMARKS / "logs"
RESULTS = BENCHMARKS / "results"


def done_runs(name: str, logs: Path = LOGS) -> int:
    folder = logs / name
    return sum(1 for path in folder.glob(f"*/{grid.DONE_FILE}")) if folder.is_dir() else 0


def list_studies() -> int:
    rows = []
    for name in study_names():
        study = load_study(name)
        report = "yes" if (RESULTS / f"{name}.md").is_file() else "no"
        rows.append((name, f"{done_runs(name)}/{study.n_runs}", report, study.title))
    width = max((len(row[0]) for row in rows), default=5)
    print(f"{'study':<{width}}  runs done  report  title")
    for name, runs, report, title in rows:
        print(f"{name:<{width}}  {runs:>9}  {report:>6}  {title}")
    return 0


def run_study(name: str, jobs: int, dry_run: bool) -> int:
    import run

    args = load_study(name).runner_args(jobs=jobs) + (["--dry-run"] if dry_run else [])
    sys.argv[0] = "benchmarks/run.py"  # the command recorded in grid.json runs the same grid again
    return run.main(args)


def report_study(name: str) -> int:
    script, args = load_study(name).report_args()
    module = importlib.import_module(Path(script).stem)
    return int(module.main(args) or 0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="the studies, their runs and reports")
    run_parser = commands.add_parser("run", help="run or resume a study")
    run_parser.add_argument("study")
    run_parser.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    run_parser.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    report_parser = commands.add_parser("report", help="build a study's report from its finished runs")
    report_parser.add_argument("study")
    args = parser.parse_args(argv)
    try:
        if args.command == "list":
            return list_studies()
        if args.command == "run":
            return run_study(args.study, args.jobs, args.dry_run)
        return report_study(args.study)
    except StudyError as error:
        print(f"python -m benchmarks: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
