"""``python -m benchmarks list | run STUDY | report STUDY | tune TUNING``: the studies of ``benchmarks/studies/`` and
the tunings of ``benchmarks/tunings/``.

    python -m benchmarks list                      # every study: runs, how many are done, its report
    python -m benchmarks run ppg_lunarlander       # run or resume it (2 runs at a time, one torch thread each)
    python -m benchmarks run ppg_lunarlander --dry-run
    python -m benchmarks report ppg_lunarlander    # benchmarks/results/ppg_lunarlander.md and its plots
    python -m benchmarks report --all --check      # exit 0 only if every study's report equals its rebuild
    python -m benchmarks tune minatar              # a tuning of benchmarks/tunings/: run or resume its Optuna studies
    python -m benchmarks report minatar            # its records, then benchmarks/results/tuning_minatar.md

Run it from the repository's root. ``run`` trains into ``benchmarks/logs/<study>/`` (not committed: models, monitor
files, logs); ``report`` first writes the run record of every finished run there into ``benchmarks/records/<study>/``
(committed), then builds the report from the records alone, so ``--check`` rebuilds it on any clean checkout. A
report without committed records cannot be rebuilt, so it fails the check.

``run`` and ``report`` call ``benchmarks/run.py`` and the study's report script with the arguments the study file
implies, so a study runs exactly as its runner command would.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
import tempfile
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCHMARKS))  # the scripts import one another (grid, run, report) as top-level modules

import grid  # noqa: E402
import records  # noqa: E402
import tune  # noqa: E402
from study import Study, StudyError, load_study, study_names  # noqa: E402

LOGS = BENCHMARKS / "logs"
RESULTS = BENCHMARKS / "results"
RECORDS = records.RECORDS
ARCHIVE = RESULTS / "archive"  # reports whose runs' raw logs were lost: kept for the record, not rebuildable
SNIPPETS = RESULTS / "snippets"  # each comparison report's headline, quoted by the README and the docs
#: where the README and the docs quote a report: ``<!-- results:STUDY -->text<!-- /results -->``, text generated
QUOTE = re.compile(r"(<!-- results:(?P<name>[\w-]+) -->)(?P<body>.*?)(<!-- /results -->)", re.S)


def quoting_files() -> list[Path]:
    """The hand-written pages that may quote generated results (generated reports hold no quotes)."""
    repo = BENCHMARKS.parent
    docs = sorted(path for path in (repo / "docs").rglob("*.md") if "_build" not in path.parts)
    return [repo / "README.md", *docs]


def quote_snippets(names: set[str]) -> list[Path]:
    """Put the current headline of each study in ``names`` wherever the README or the docs quote it; the files
    changed."""
    changed = []
    for path in quoting_files():
        text = path.read_text()

        def fill(match: re.Match[str]) -> str:
            snippet = SNIPPETS / f"{match['name']}.md"
            if match["name"] not in names or not snippet.is_file():
                return match[0]
            return match[1] + snippet.read_text().strip() + match[4]

        new = QUOTE.sub(fill, text)
        if new != text:
            path.write_text(new)
            changed.append(path)
    return changed


def misquotes() -> list[str]:
    """Quotes in the README and the docs that differ from their study's committed headline."""
    problems = []
    for path in quoting_files():
        for match in QUOTE.finditer(path.read_text()):
            snippet = SNIPPETS / f"{match['name']}.md"
            where = f"{path.relative_to(BENCHMARKS.parent)}: the quote of {match['name']}"
            if not snippet.is_file():
                problems.append(f"{where} has no generated headline (benchmarks/results/snippets/{match['name']}.md)")
            elif match["body"].strip() != snippet.read_text().strip():
                problems.append(f"{where} differs from its generated headline")
    return problems


def recorded_runs(study: Study, borrowed: bool = False) -> int:
    """How many of the study's own runs have a run record (committed or just collected); with ``borrowed``, those
    kept under another study (``runs_from``) too. A study none of whose own runs has a record has not run."""
    specs = [spec for spec in study.run_specs() if borrowed or spec.algo not in study.runs_from]
    return sum(records.record_path(RECORDS, study.records_study(spec), spec.run_id).is_file() for spec in specs)


def list_studies() -> int:
    rows = []
    for name in study_names():
        study = load_study(name)
        report = f"in {study.reported_in}" if study.reported_in else ", ".join(report_files(study))
        rows.append((name, f"{recorded_runs(study, borrowed=True)}/{study.n_runs}", report, study.title))
    width = max((len(row[0]) for row in rows), default=5)
    report_width = max((len(row[2]) for row in rows), default=6)
    print(f"{'study':<{width}}  recorded  {'report':<{report_width}}  title")
    for name, runs, report, title in rows:
        print(f"{name:<{width}}  {runs:>8}  {report:<{report_width}}  {title}")
    print("\ntunings (benchmarks/tunings/; recorded: studies with records / variants x envs)")
    for name in tune.tuning_names():
        tuning = tune.load_tuning(name)
        recorded = f"{len(tune.load_records(tuning))}/{len(tuning.pairs())}"
        print(f"{name:<{width}}  {recorded:>8}  tuning_{name}.md  {tuning.title}")
    return 0


def report_tuning(name: str, out: Path = RESULTS) -> int:
    tuning = tune.load_tuning(name)
    for path in tune.collect(tuning):
        print(f"recorded {path.relative_to(BENCHMARKS.parent)}")
    if not tune.load_records(tuning):
        print(f"tuning {name}: no trials recorded yet (python -m benchmarks tune {name})", file=sys.stderr)
        return 1
    print(f"wrote {tune.report_tuning(tuning, out).relative_to(BENCHMARKS.parent)}")
    return 0


def check_tunings(written: set[str], names: list[str] | None = None) -> int:
    """Check the tunings ``names`` (default: every one) that have records; the number that fail."""
    failures = 0
    for name in tune.tuning_names() if names is None else names:
        tuning = tune.load_tuning(name)
        if not tune.load_records(tuning):
            print(f"tuning {name}: no trials recorded yet, no report")
            continue
        problem = tune.check_tuning(tuning, RESULTS)
        written.add(f"tuning_{name}.md")
        failures += bool(problem)
        print(f"tuning {name}: {problem or 'equals its rebuild'}")
    return failures


def report_files(study: Study) -> list[str]:
    """The report scripts of a study."""
    return [script for script, _ in study.report_args()]


def run_study(
    name: str,
    jobs: int,
    threads: int,
    flags: list[str],
    variants: list[str] | None = None,
    seeds: list[int] | None = None,
    envs: list[str] | None = None,
) -> int:
    import run

    status = 0
    study = load_study(name)
    invocations = study.runner_invocations(jobs=jobs, threads=threads, variants=variants, seeds=seeds, envs=envs)
    for label, other in study.runs_from.items():
        if variants is None:
            print(f"{name}: the runs of {label!r} are those of study {other!r} (python -m benchmarks run {other})")
    program, sys.argv[0] = sys.argv[0], "benchmarks/run.py"  # grid.json records a command that runs the grid again
    try:
        for args in invocations:
            status = max(status, run.main(args + flags))
    finally:
        sys.argv[0] = program
    return status


def included_studies(name: str) -> list[str]:
    """The study and the studies reported in its report."""
    return [name, *(other for other in study_names() if load_study(other).reported_in == name)]


def report_study(name: str, out: Path = RESULTS, collect: bool = True) -> int:
    """Build a study's reports (markdown and plots) into ``out`` from the run records, after recording the finished
    runs of ``benchmarks/logs/<study>/`` (and of the studies reported with it) when ``collect``."""
    study = load_study(name)
    if study.reported_in:
        print(f"{name}: its runs are reported in study {study.reported_in}")
        return report_study(study.reported_in, out, collect)
    for included in included_studies(name) if collect else []:
        if (LOGS / included).is_dir():
            records.collect(included, LOGS, RECORDS)
    if study.runs_from and not recorded_runs(study):
        print(f"{name}: none of its own runs is recorded yet, no report", file=sys.stderr)
        return 1
    status = 0
    for script, args in study.report_args():
        module = importlib.import_module(Path(script).stem)
        status = max(status, int(module.main([*args, "--records", str(RECORDS), "--out", str(out)]) or 0))
    if out == RESULTS:
        # the study's headline, and those of its further reports (``<name>_<report>``, e.g. path_following_paths)
        headlines = {name, *(p.stem for p in SNIPPETS.glob(f"{name}_*.md"))}
        for path in quote_snippets(headlines):
            print(f"quoted the new headline of {name} in {path.relative_to(BENCHMARKS.parent)}")
        for other in borrowing_studies(name):  # their reports read this study's records too
            print(f"{other} reads runs of {name}: its report too")
            status = max(status, report_study(other, out, collect=False))
    return status


def borrowing_studies(name: str) -> list[str]:
    """The studies with runs of their own recorded that take some of their runs from study ``name`` (runs_from)."""
    borrowing = [load_study(other) for other in study_names() if other != name]
    return [other.name for other in borrowing if name in other.runs_from.values() and recorded_runs(other)]


def check_report(name: str, written: set[str] | None = None) -> str:
    """'' if the committed reports of study ``name`` equal their rebuild from the committed records, else why not."""
    study = load_study(name)
    if not recorded_runs(study):
        return f"cannot rebuild: no run records committed in benchmarks/records/{name}"
    for included in included_studies(name):
        other = load_study(included)
        own = records.load(RECORDS, included)[0]
        # the runs kept under another study (runs_from) must be runs of this study too, and kept there only
        problems = [
            f"record {r['run_id']}: variant {r['algo']!r} takes its runs from study {other.runs_from[r['algo']]!r}"
            for r in own
            if r["algo"] in other.runs_from
        ]
        recorded = own + records.load_runs_from(RECORDS, other.runs_from, other.run_specs())[0]
        problems += [problem for record in recorded for problem in other.record_problems(record)]
        if problems:
            return f"{len(problems)} record(s) of study {included} are not its runs, first: {problems[0]}"
    with tempfile.TemporaryDirectory(prefix=f"report_{name}_") as tmp:
        if report_study(name, Path(tmp), collect=False) != 0:
            return "the report script failed"
        rebuilt = sorted(Path(tmp).rglob("*.md"))
        if not rebuilt:
            return "the report scripts wrote no markdown"
        if written is not None:
            written.update(str(path.relative_to(tmp)) for path in rebuilt)
        return grid.rebuild_problem(Path(tmp), RESULTS)
    return ""


def is_archived(name: str) -> bool:
    """A study without run records whose report was moved to the archive because its runs' logs were lost."""
    return (ARCHIVE / f"{name}.md").is_file() and not recorded_runs(load_study(name))


def check_reports(names: list[str]) -> int:
    failures = checked = 0
    written: set[str] = set()
    for name in names:
        if load_study(name).reported_in:
            print(f"{name}: reported in {load_study(name).reported_in}")
            continue
        if is_archived(name):
            print(f"{name}: not rebuildable, its raw logs were lost (report in benchmarks/results/archive/{name}.md)")
            continue
        if not recorded_runs(load_study(name)) and not (RESULTS / f"{name}.md").is_file():
            print(f"{name}: no runs recorded yet, no report")
            continue
        problem = check_report(name, written)
        checked += 1
        failures += bool(problem)
        print(f"{name}: {problem or 'equals its rebuild'}")
    print(f"{checked - failures} of {checked} studies' reports equal their rebuild")
    failures += check_tunings(written)
    # (a study's or a tuning's report that this check did not rebuild is not a measurement script's)
    studies = {*study_names(), *(f"tuning_{name}" for name in tune.tuning_names())}
    others = sorted(p.name for p in RESULTS.glob("*.md") if p.name not in written and p.stem not in studies)
    if others:
        print(f"not built from run records (written by measurement scripts): {', '.join(others)}")
    quotes = misquotes()
    for problem in quotes:
        print(problem)
    print(f"README and docs: {'every quoted headline equals its report' if not quotes else f'{len(quotes)} misquote(s)'}")
    return 1 if failures or quotes else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="the studies, their runs and reports")
    run_parser = commands.add_parser("run", help="run or resume a study")
    run_parser.add_argument("study")
    run_parser.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    run_parser.add_argument("--threads", type=int, default=1, help="torch threads per run (default 1)")
    run_parser.add_argument("--variants", nargs="+", metavar="LABEL", help="only these variants (default: all)")
    run_parser.add_argument("--seeds", nargs="+", type=int, metavar="SEED", help="only these seeds (default: all)")
    run_parser.add_argument("--envs", nargs="+", metavar="ENV", help="only these envs (default: all)")
    run_parser.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    run_parser.add_argument("--oversubscribe", action="store_true", help="allow more threads than CPUs")
    run_parser.add_argument("--backend", choices=("local", "ray"), default="local", help="where runs train (default local)")
    run_parser.add_argument("--ray-address", help="a running Ray cluster (with --backend ray; default: a local one)")
    tune_parser = commands.add_parser("tune", help="run or resume a tuning (benchmarks/tunings/)")
    tune_parser.add_argument("tuning")
    tune_parser.add_argument("--workers", type=int, help="processes per Optuna study (default: the tuning file's)")
    tune_parser.add_argument("--variants", nargs="+", metavar="LABEL", help="only these variants (default: all)")
    tune_parser.add_argument("--dry-run", action="store_true", help="print the worker commands, run nothing")
    report_parser = commands.add_parser("report", help="build a study's (or a tuning's) report from its records")
    report_parser.add_argument("study", nargs="?", help="the study or tuning (or --all)")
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
            flags += ["--backend", args.backend] + (["--ray-address", args.ray_address] if args.ray_address else [])
            return run_study(args.study, args.jobs, args.threads, flags, args.variants, args.seeds, args.envs)
        if args.command == "tune":
            tuning = tune.load_tuning(args.tuning)
            return tune.run_tuning(tuning, workers=args.workers, labels=args.variants, dry_run=args.dry_run)
        if args.study in tune.tuning_names():  # (tuning and study names differ: load_tuning checks)
            return check_tunings(set(), [args.study]) if args.check else report_tuning(args.study)
        names = study_names() if args.all else [load_study(args.study).name]
        if args.check:
            return check_reports(names)
        if args.all:  # each report once, of the studies (and tunings) with records
            names = [n for n in names if not load_study(n).reported_in and recorded_runs(load_study(n))]
            tunings = [n for n in tune.tuning_names() if tune.load_records(tune.load_tuning(n))]
            return max([report_study(name) for name in names] + [report_tuning(name) for name in tunings])
        return max(report_study(name) for name in names)
    except StudyError as error:
        print(f"python -m benchmarks: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
