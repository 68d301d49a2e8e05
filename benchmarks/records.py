"""Run records: one compact, versioned JSON file per finished benchmark run, without models, logs or machine paths.

A record holds what a report needs to rebuild its numbers: the configuration the run actually used (rl-zoo3's saved
``config.yml``), the command with paths made relative to the run folder, software versions and git commit, CPU and
wall seconds, the machine's CPU count and load while it ran, the evaluation curve (every episode's return), and the
``train/*`` scalars of SB3's logger read from ``progress.csv`` (never from the printed tables; runs made before the
runner wrote ``progress.csv`` have none, and their record says so).

    python benchmarks/records.py collect kfold_npg_rllab          # benchmarks/logs/<grid>/ -> benchmarks/records/<grid>/
    python benchmarks/records.py show benchmarks/records/kfold_npg_rllab/npg_k1_Hopper-v5_s0.json
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import sys
from pathlib import Path
from typing import Any

import grid
import numpy as np

SCHEMA = "sb3-pgx-run-record/1"
RECORDS = Path(__file__).resolve().parent / "records"
SIGNIFICANT_DIGITS = 8  # of every float in a record: returns print as their logs' do, and the files stay small
AFTER_RUN_FILE = "after_run.json"  # in a run folder: what a study's after-run script measured

#: keys of ``done.json`` copied into the record as they are
COPIED = (
    "algo",
    "env",
    "seed",
    "run_id",
    "n_timesteps_requested",
    "n_timesteps",
    "trained_timesteps",
    "n_envs",
    "eval_freq",
    "eval_episodes",
    "effective_eval_freq",
    "threads",
    "extra_args",
    "params",
    "cpu_seconds",
    "wall_seconds",
    "steps_per_second",
    "cpu_count",
    "load_average",
    "started_at",
    "finished_at",
)


def compact(value: Any) -> Any:
    """``value`` as plain JSON: floats rounded to ``SIGNIFICANT_DIGITS`` (NaN and inf as ``None``), numpy scalars and
    arrays as numbers and lists, anything else that JSON cannot hold as its ``str``."""
    if isinstance(value, dict):
        return {str(key): compact(item) for key, item in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [compact(item) for item in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return float(f"{number:.{SIGNIFICANT_DIGITS}g}") if math.isfinite(number) else None
    if value is None or isinstance(value, str):
        return value
    return str(value)


def portable_command(argv: list[str], run_folder: Path) -> list[str]:
    """The run's command as anyone would type it: the run folder as ``RUN``, then ``grid.portable_args``."""
    recorded = argv[argv.index("-f") + 1] if "-f" in argv[:-1] else str(run_folder)
    return grid.portable_args(["RUN" if arg == recorded else arg for arg in argv])


def read_progress(exp_dir: Path | None) -> dict[str, list[float | None]]:
    """The ``time/total_timesteps`` and ``train/*`` columns of SB3's ``progress.csv`` (empty without one)."""
    path = exp_dir / "progress.csv" if exp_dir is not None else None
    if path is None or not path.is_file():
        return {}
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    keys = sorted({key for row in rows for key in row if key == "time/total_timesteps" or key.startswith("train/")})
    return {key: [float(row[key]) if row.get(key) not in (None, "") else None for row in rows] for key in keys}


def parse_sb3_tables(text: str) -> list[dict[str, float]]:
    """Every table SB3's stdout logger printed, as ``{"section/key": value}`` (non-numeric values skipped).

    Only for recording runs made before the runner wrote ``progress.csv``: their printed logs are all that holds
    their ``train/*`` scalars, so their records are made from those once, and say so."""
    tables: list[dict[str, float]] = []
    current: dict[str, float] = {}
    section = ""
    for line in text.splitlines():
        if line.startswith("---"):
            if current:
                tables.append(current)
            current, section = {}, ""
            continue
        if not (line.startswith("|") and line.rstrip().endswith("|")):
            continue
        cells = line.strip().strip("|").split("|")
        if len(cells) != 2:
            continue
        key, value = cells[0][1:].rstrip(), cells[1].strip()  # drop the one space of cell padding
        if not key.startswith(" "):
            section = key.strip()
            continue
        with contextlib.suppress(ValueError):
            current[section + key.strip()] = float(value)
    if current:
        tables.append(current)
    return tables


def read_printed_train(log: str) -> dict[str, list[float | None]]:
    """The ``time/total_timesteps`` and ``train/*`` values of the printed tables that have ``train/*`` keys, as
    columns like :func:`read_progress`'s."""
    rows = [table for table in parse_sb3_tables(log) if any(key.startswith("train/") for key in table)]
    keys = sorted({key for row in rows for key in row if key == "time/total_timesteps" or key.startswith("train/")})
    return {key: [row.get(key) for row in rows] for key in keys}


def read_train(run_folder: Path, exp_dir: Path | None) -> tuple[dict[str, list[float | None]], str]:
    """The run's ``train/*`` scalars and where they come from: SB3's ``progress.csv``, else (older runs) the tables
    SB3 printed into the run's training log."""
    train = read_progress(exp_dir)
    if train:
        return train, "progress.csv"
    train = read_printed_train(grid.read_log(run_folder))
    if train:
        return train, "train.log: SB3's printed tables (the run predates progress.csv; values as printed, 4-5 digits)"
    return {}, "none: the run predates progress.csv logging and printed no train/* table"


def read_evaluations(exp_dir: Path | None) -> dict[str, list]:
    """Every evaluation: total timesteps, each episode's return and length (``evaluations.npz``)."""
    timesteps, returns, lengths = grid.load_evaluation_data(exp_dir)
    return {"timesteps": timesteps.tolist(), "returns": returns.tolist(), "lengths": lengths.tolist()}


def build_record(run_folder: Path, study: str) -> dict[str, Any]:
    """The record of one finished run folder of a grid (``ValueError`` if the run is not done)."""
    done = grid.read_json(run_folder / grid.DONE_FILE)
    if done is None or done.get("status") != "done":
        raise ValueError(f"{run_folder}: not a finished run (no done.json with status 'done')")
    exp_dir = grid.experiment_dir(run_folder, done["algo"])
    argv = done.get("argv") or []
    train, train_source = read_train(run_folder, exp_dir)
    software = dict(done.get("software") or {})
    record = compact(
        {
            "schema": SCHEMA,
            "study": study,
            **{key: done.get(key) for key in COPIED},
            "zoo_algo": argv[argv.index("--algo") + 1] if "--algo" in argv[:-1] else done["algo"],
            "command": portable_command(argv, run_folder),
            "config": None,  # below, unrounded
            "hyperparams_file": grid.portable_path(done["hyperparams_file"]) if done.get("hyperparams_file") else None,
            "commit": software.pop("commit", "unknown"),
            "software": software,
            "evaluations": read_evaluations(exp_dir),
            "train": train,
            "train_source": train_source,
        }
    )
    # the configuration as the run used it (YAML values, not rounded like the measurements): studies compare it
    # with what their hyperparameter files give
    record["config"] = grid.read_zoo_yaml(exp_dir, "config.yml")
    after_run = grid.read_json(run_folder / AFTER_RUN_FILE)
    if after_run is not None:  # what the study's after-run script measured on the finished run, as it wrote it
        record["after_run"] = after_run
    return record


def write_record(path: Path, record: dict[str, Any]) -> None:
    """A record as JSON with one top-level key per line and each value on that line (compact, yet diffs show
    which part of a record changed), written atomically."""
    body = ",\n".join(f" {json.dumps(key)}: {json.dumps(value, separators=(',', ':'))}" for key, value in record.items())
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("{\n" + body + "\n}\n")
    tmp.replace(path)


def record_path(records: Path, study: str, run_id: str) -> Path:
    return records / study / f"{run_id}.json"


def portable_invocation(invocation: dict[str, Any]) -> dict[str, Any]:
    """A runner invocation of ``grid.json`` without machine paths: the command as run from the repository's root, no
    interpreter path, and the working directory only where the command needs it (relative to the checkout; dropped
    when it is a checkout's root or outside one)."""
    kept = {key: value for key, value in invocation.items() if key not in ("python", "cwd")}
    kept["command"] = grid.repo_relative_command(invocation["command"])
    cwd = grid.portable_path(invocation.get("cwd") or "")
    if cwd and not Path(cwd).is_absolute() and not grid.runs_from_repo_root(kept["command"]):
        kept["cwd"] = cwd
    return kept


def collect(study: str, logs: Path, records: Path) -> list[Path]:
    """Write the record of every finished run of grid ``study`` under ``records/<study>/``, and its runner
    invocations as ``records/<study>/grid.json``; return the run records written."""
    written = []
    folder = records / study
    for run_folder in sorted(path for path in (logs / study).iterdir() if (path / grid.DONE_FILE).is_file()):
        record = build_record(run_folder, study)
        path = record_path(records, study, record["run_id"])
        path.parent.mkdir(parents=True, exist_ok=True)
        write_record(path, record)
        written.append(path)
    local = (grid.read_json(logs / study / grid.GRID_FILE) or {}).get("invocations", [])
    if local:
        # a fresh checkout resuming a study has the committed invocations and its own: keep both, once each
        committed = (grid.read_json(folder / grid.GRID_FILE) or {}).get("invocations", [])
        merged = {(i["command"], i.get("date")): i for i in [*committed, *(portable_invocation(i) for i in local)]}
        invocations = sorted(merged.values(), key=lambda invocation: str(invocation.get("date")))
        folder.mkdir(parents=True, exist_ok=True)
        grid.write_json(folder / grid.GRID_FILE, {"name": study, "invocations": invocations})
    return written


def read_record(path: Path, schema: str = SCHEMA) -> dict[str, Any]:
    """One record file; ``ValueError`` for a record of another schema, so that a report never reads a format it does
    not know."""
    record = json.loads(path.read_text())
    if record.get("schema") != schema:
        raise ValueError(f"{path}: schema {record.get('schema')!r}, this code reads {schema!r}")
    return record


def load(records: Path, study: str) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The run records of ``study`` (by run id) and its runner invocations; ``ValueError`` for a record of another
    schema, so that a report never reads a format it does not know."""
    folder = records / study
    runs = []
    for path in sorted(folder.glob("*.json")):
        if path.name == grid.GRID_FILE:
            continue
        runs.append(read_record(path))
    invocations = (grid.read_json(folder / grid.GRID_FILE) or {}).get("invocations", [])
    return runs, invocations


def load_runs_from(
    records: Path, runs_from: dict[str, str], planned: list[grid.RunSpec]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The records of the runs of ``planned`` that are kept under another study (``runs_from``: variant label ->
    that study, a study file's ``runs_from`` variants), and that study's runner invocations that trained some of
    them, each with its ``"study"``."""
    found, invocations = [], []
    for other in sorted(set(runs_from.values())):
        wanted = {spec for spec in planned if runs_from.get(spec.algo) == other}
        runs, trained_by = load(records, other)
        found += [r for r in runs if grid.RunSpec(r["algo"], r["env"], int(r["seed"])) in wanted]
        for invocation in trained_by:
            if {grid.RunSpec.from_dict(run) for run in invocation.get("runs", [])} & wanted:
                invocations.append({**invocation, "study": other})
    return found, invocations


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    collect_parser = commands.add_parser("collect", help="write the records of a grid's finished runs")
    collect_parser.add_argument("study", help="grid name: its runs are in <logs>/<study>/")
    collect_parser.add_argument("--logs", type=Path, default=Path(__file__).resolve().parent / "logs")
    collect_parser.add_argument("--records", type=Path, default=RECORDS)
    show_parser = commands.add_parser("show", help="summarise one record")
    show_parser.add_argument("record", type=Path)
    args = parser.parse_args(argv)

    if args.command == "collect":
        if not (args.logs / args.study).is_dir():
            parser.error(f"no grid folder {args.logs / args.study}")
        written = collect(args.study, args.logs, args.records)
        total = sum(path.stat().st_size for path in written)
        print(f"{len(written)} record(s) in {args.records / args.study} ({total / 1024:.0f} KiB)")
        return 0
    record = json.loads(args.record.read_text())
    evaluations = record["evaluations"]
    final = np.mean(evaluations["returns"][-1]) if evaluations["returns"] else float("nan")
    print(f"{record['run_id']} ({record['schema']}, commit {record['commit']}): {record['trained_timesteps']} steps")
    print(f"  {len(evaluations['timesteps'])} evaluations, final mean return {final:.1f}")
    print(f"  CPU {record['cpu_seconds']} s, wall {record['wall_seconds']} s; train scalars: {record['train_source']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
