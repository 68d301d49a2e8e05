"""``python -m benchmarks list | run STUDY | report STUDY``: the benchmark studies of ``benchmarks/studies/``.

    python -m benchmarks list                      # every study: runs, how many are done, its report
    python -m benchmarks run ppg_lunarlander       # run or resume it (2 runs at a time, one torch thread each)
    python -m benchmarks run ppg_lunarlander --dry-run
    python -m benchmarks report ppg_lunarlander    # benchmarks/results/ppg_lunarlander.md and its plots
    python -m benchmarks report --all --check      # exit 0 only if every study's report equals its rebuild

Run it from the repository's root. A report whose runs were not committed cannot be rebuilt, so it fails the check.

``run`` and ``report`` call ``benchmarks/run.py`` and the study's report script with the arguments the study file
implies, so a study runs exactly as its runner command would.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import sys
import tempfile
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCHMARKS))  # the scripts import one another (grid, run, report) as top-level modules

import grid  # noqa: E402
from study import Study, StudyError, load_study, study_names  # noqa: E402

LOGS = BENCHMARKS / "logs"
RESULTS = BENCHMARKS / "results"


def done_runs(study: Study, logs: Path = LOGS) -> int:
    """How many of the study's own runs have finished (a ``done.json`` in their run folder)."""
    return sum((grid.run_dir(logs, study.name, spec) / grid.DONE_FILE).is_file() for spec in study.run_specs())


def list_studies() -> int:
    rows = []
    for name in study_names():
        study = load_study(name)
        report = "yes" if (RESULTS / f"{name}.md").is_file() else "no"
        rows.append((name, f"{done_runs(study)}/{study.n_runs}", report, study.title))
    width = max((len(row[0]) for row in rows), default=5)
    print(f"{'study':<{width}}  runs done  report  title")
    for name, runs, report, title in rows:
        print(f"{name:<{width}}  {runs:>9}  {report:>6}  {title}")
    return 0


def run_study(name: str, jobs: int, threads: int, flags: list[str]) -> int:
    import run

    args = load_study(name).runner_args(jobs=jobs, threads=threads) + flags
    program, sys.argv[0] = sys.argv[0], "benchmarks/run.py"  # grid.json records a command that runs the grid again
    try:
        return run.main(args)
    finally:
        sys.argv[0] = program


def report_study(name: str, out: Path = RESULTS) -> int:
    """Build a study's report (markdown and plots) into ``out``."""
    script, args = load_study(name).report_args()
    module = importlib.import_module(Path(script).stem)
    return int(module.main([*args, "--out", str(out)]) or 0)


def check_report(name: str) -> str:
    """'' if the committed report of study ``name`` equals its rebuild from the committed runs, else why not."""
    committed = RESULTS / f"{name}.md"
    if not committed.is_file():
        return "no committed report"
    study = load_study(name)
    if study.report != "comparison":
        return "cannot check: a script report (it writes its own files)"
    if not done_runs(study):
        return f"cannot rebuild: no finished runs committed in benchmarks/logs/{name}"
    with tempfile.TemporaryDirectory(prefix=f"report_{name}_") as tmp:
        if report_study(name, Path(tmp)) != 0:
            return "the report script failed"
        rebuilt = (Path(tmp) / f"{name}.md").read_text().splitlines()
    diff = list(difflib.unified_diff(committed.read_text().splitlines(), rebuilt, lineterm="", n=0))[2:]  # no headers
    changed = [line for line in diff if not line.startswith("@@")]
    return f"differs from its rebuild in {len(changed)} line(s), first: {changed[0][:100]!r}" if changed else ""


def check_reports(names: list[str]) -> int:
    failures = 0
    for name in names:
        problem = check_report(name)
        failures += bool(problem)
        print(f"{name}: {problem or 'equals its rebuild'}")
    print(f"{len(names) - failures} of {len(names)} report(s) equal their rebuild")
    return 1 if failures else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="the studies, their runs and reports")
    run_parser = commands.add_parser("run", help="run or resume a study")
    run_parser.add_argument("study")
    run_parser.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    run_parser.add_argument("--threads", type=int, default=1, help="torch threads per run (default 1)")
    run_parser.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    run_parser.add_argument("--oversubscribe", action="store_true", help="allow more threads than CPUs")
    report_parser = commands.add_parser("report", help="build a study's report from its finished runs")
    report_parser.add_argument("study", nargs="?", help="the study (or --all)")
    report_parser.add_argument("--all", action="store_true", help="every study")
    report_parser.add_argument("--check", action="store_true", help="rebuild elsewhere and compare with the committed report")
    args = parser.parse_args(argv)
    if args.command == "report" and bool(args.study) == args.all:
        parser.error("report: give one STUDY or --all")
    try:
        if args.command == "list":
            return list_studies()
        if args.command == "run":
            flags = [flag for flag, on in (("--dry-run", args.dry_run), ("--oversubscribe", args.oversubscribe)) if on]
            return run_study(args.study, args.jobs, args.threads, flags)
        names = study_names() if args.all else [load_study(args.study).name]
        if args.check:
            return check_reports(names)
        return max(report_study(name) for name in names)
    except StudyError as error:
        print(f"python -m benchmarks: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
