"""Hyperparameter tunings as data: ``benchmarks/tunings/<name>.yml``, run as rl-zoo3 Optuna studies through our
command line, recorded trial by trial, reported from the records.

A tuning file gives every variant the same trial budget, so that the tuned entries it produces compare fairly::

    title: PPO and PPG on MinAtar Breakout-v1 at equal trial budgets
    variants:                 # label -> zoo algorithm, optional hyperparameter file and overrides (as in a study)
      ppo: {algo: ppo}
      ppg: {algo: ppg}
      ppg_capped: {algo: ppg, bounds: {n_epochs: "1,5"}}   # a variant's own bounds add to (or replace) the file's
    envs: [MinAtar/Breakout-v1]
    trials: 24                # per variant and env: trials that ran to the end or were pruned
    budget: 500000            # steps per trial
    evaluations: 5            # per trial (the pruner's checkpoints); the last one is the trial's value
    eval_episodes: 10
    sampler: tpe              # rl-zoo3's --sampler
    pruner: median            # rl-zoo3's --pruner
    workers: 2                # processes filling each variant's study at once (one torch thread each)
    heartbeat: 60             # seconds: a killed worker's trial is marked failed after two silent intervals
    bounds:                   # optional, for every variant: narrower ranges of sampled parameters (``--bound``)
      batch_size_pow: "5:10"

    python -m benchmarks tune NAME [--workers N] [--variants ...] [--dry-run]   # run or resume
    python -m benchmarks report NAME            # records/tunings/NAME/*.json, then results/tuning_NAME.md

Each (variant, env) is one Optuna study in a journal file under ``benchmarks/logs/tunings/NAME/`` (not committed),
filled by ``workers`` processes of ``python -m sb3_pgx train -optimize`` with ``--max-total-trials``; running the
command again resumes it. The record of each study (every trial's state, value, parameters, intermediate values and
duration, the software and commit) is committed; the report, built from the records alone, gives per env the trials
and best value of each variant, the best trial's keywords as an entry for a hyperparameter file, and the best value
so far against the trial number.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import grid
import records
import yaml
from study import REPO, StudyError, Variant, _distinct, _is_int, _require, _variant, study_names

BENCHMARKS = Path(__file__).resolve().parent
TUNINGS = BENCHMARKS / "tunings"
LOGS = BENCHMARKS / "logs" / "tunings"
RECORDS = records.RECORDS / "tunings"
SCHEMA = "sb3-pgx-tuning-record/1"
KEYS = {
    "title",
    "variants",
    "envs",
    "trials",
    "budget",
    "evaluations",
    "eval_episodes",
    "sampler",
    "pruner",
    "workers",
    "heartbeat",
    "bounds",
}
SAMPLERS = ("tpe", "random", "auto")  # rl-zoo3's --sampler choices
PRUNERS = ("median", "halving", "none")  # rl-zoo3's --pruner choices
COUNTED = ("COMPLETE", "PRUNED")  # the trial states rl-zoo3's --max-total-trials counts (with RUNNING)
STATUS_EVERY = 300.0  # seconds between progress lines


@dataclass(frozen=True)
class Tuning:
    name: str
    title: str
    variants: tuple[Variant, ...]
    envs: tuple[str, ...]
    trials: int
    budget: int
    evaluations: int
    eval_episodes: int
    sampler: str = "tpe"
    pruner: str = "median"
    workers: int = 2
    heartbeat: int = 60
    bounds: tuple[tuple[str, str], ...] = ()  # (parameter, "LOW:HIGH" or "A,B,..."), given to every worker
    variant_bounds: tuple[tuple[str, tuple[tuple[str, str], ...]], ...] = ()  # (label, its own bounds)

    def bounds_of(self, variant: Variant) -> tuple[tuple[str, str], ...]:
        """The bounds of ``variant``'s workers: the file's, then the variant's own (which replace a file's bound on the
        same parameter)."""
        merged = dict(self.bounds)
        merged.update(dict(self.variant_bounds).get(variant.label, ()))
        return tuple(merged.items())

    def pairs(self) -> list[tuple[Variant, str]]:
        return [(variant, env) for variant in self.variants for env in variant.runs_on(self.envs)]


def slug(env: str) -> str:
    """An env id as part of a file name (``MinAtar/Breakout-v1`` -> ``MinAtar-Breakout-v1``)."""
    return env.replace("/", "-")


def pair_id(variant: Variant, env: str) -> str:
    return f"{variant.label}_{slug(env)}"


def load_tuning(name: str, folder: Path = TUNINGS) -> Tuning:
    """Read and check ``<folder>/<name>.yml`` (``StudyError`` names the file and the key)."""
    path = folder / f"{name}.yml"
    where = str(path.relative_to(REPO)) if path.is_relative_to(REPO) else str(path)
    if not path.is_file():
        raise StudyError(f"no tuning {name!r} (known: {', '.join(tuning_names(folder)) or 'none'})")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise StudyError(f"{where}: not valid YAML: {error}") from None
    _require(name not in study_names(), where, f"a study is named {name!r} too: `report {name}` would be ambiguous")
    _require(isinstance(data, dict), where, "a tuning file is a mapping")
    _require(not (unknown := set(data) - KEYS), where, f"unknown key(s) {sorted(unknown)}; allowed: {sorted(KEYS)}")
    for key in ("title", "variants", "envs", "trials", "budget", "evaluations", "eval_episodes"):
        _require(key in data, where, f"{key!r} is required")
    _require(isinstance(data["variants"], dict) and data["variants"], where, "'variants' maps labels to variants")
    _require(_distinct(data["envs"], str), where, "'envs' is a list of distinct env ids")
    own_bounds = {
        str(label): _bounds(spec.pop("bounds", None), where, f"variant {label!r}: bounds")
        for label, spec in data["variants"].items()
        if isinstance(spec, dict)
    }
    variants = tuple(
        _variant(str(label), spec, where, data["envs"], runs_from=False) for label, spec in data["variants"].items()
    )
    for key in ("trials", "budget", "evaluations", "eval_episodes", "workers", "heartbeat"):
        value = data.get(key, 1)
        _require(_is_int(value) and value > 0, where, f"{key!r} is a positive integer, got {value!r}")
    for key, allowed in (("sampler", SAMPLERS), ("pruner", PRUNERS)):
        _require(data.get(key, allowed[0]) in allowed, where, f"{key!r} is one of {list(allowed)}, got {data.get(key)!r}")
    return Tuning(
        name=name,
        bounds=_bounds(data.get("bounds"), where, "bounds"),
        variant_bounds=tuple((label, bounds) for label, bounds in own_bounds.items() if bounds),
        title=str(data["title"]),
        variants=variants,
        envs=tuple(data["envs"]),
        **{key: data[key] for key in ("trials", "budget", "evaluations", "eval_episodes")},
        **{key: data[key] for key in ("sampler", "pruner", "workers", "heartbeat") if key in data},
    )


def _bounds(data: Any, where: str, key: str) -> tuple[tuple[str, str], ...]:
    """A ``bounds`` mapping (the file's or a variant's), checked: parameter -> "LOW:HIGH" or "A,B,..."."""
    data = data or {}
    _require(isinstance(data, dict), where, f'{key!r} maps sampled parameters to "LOW:HIGH" or "A,B,..."')
    from sb3_pgx.samplers import SearchBound  # (imports rl-zoo3: only for a tuning file)

    for parameter, text in data.items():
        _require(
            isinstance(text, str),
            where,
            f'{key}: {parameter}: a quoted string "LOW:HIGH" or "A,B,..." (YAML reads 5:10 unquoted as a number), '
            f"got {text!r}",
        )
        try:
            SearchBound.parse(str(text))
        except ValueError as error:
            raise StudyError(f"{where}: {key}: {parameter}: {error}") from None
    return tuple((str(parameter), str(text)) for parameter, text in data.items())


def tuning_names(folder: Path = TUNINGS) -> list[str]:
    return sorted(path.stem for path in folder.glob("*.yml"))


# ---------------------------------------------------------------------------------------------------------- running
def storage_path(logs: Path, tuning: Tuning, variant: Variant, env: str) -> Path:
    return logs / tuning.name / f"{pair_id(variant, env)}.log"


def study_name(tuning: Tuning, variant: Variant, env: str) -> str:
    return f"{tuning.name}-{pair_id(variant, env)}"


def worker_command(tuning: Tuning, variant: Variant, env: str, logs: Path, worker: int, seed: int) -> list[str]:
    """One ``python -m sb3_pgx train -optimize`` worker of the (variant, env) study."""
    storage = storage_path(logs, tuning, variant, env)
    command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", variant.algo, "--env", env, "-optimize"]
    command += ["--storage", str(storage), "--study-name", study_name(tuning, variant, env)]
    command += ["--n-trials", str(tuning.trials), "--max-total-trials", str(tuning.trials), "--n-jobs", "1"]
    command += ["--sampler", tuning.sampler, "--pruner", tuning.pruner, "-n", str(tuning.budget)]
    command += ["--n-evaluations", str(tuning.evaluations), "--eval-episodes", str(tuning.eval_episodes)]
    command += ["--heartbeat-interval", str(tuning.heartbeat), "--seed", str(seed), "--num-threads", "1"]
    command += [f"--bound={parameter}={text}" for parameter, text in tuning.bounds_of(variant)]
    command += ["--no-optim-plots", "-f", str(storage.with_suffix("") / f"worker{worker}")]
    if variant.hyperparams:
        command += ["--conf-file", str(REPO / variant.hyperparams)]
    if variant.overrides_for(env):
        command += ["--hyperparams", *(f"{key}:{value}" for key, value in variant.overrides_for(env).items())]
    return command


def open_study(storage: Path, name: str) -> Any:
    """The Optuna study in journal file ``storage`` (``None`` if there is none yet)."""
    import optuna

    if not storage.is_file():
        return None
    journal = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(storage)))
    try:
        return optuna.load_study(study_name=name, storage=journal)
    except KeyError:
        return None


def counted_trials(study: Any) -> int:
    return 0 if study is None else sum(trial.state.name in COUNTED for trial in study.trials)


def progress(tuning: Tuning, variant: Variant, env: str, logs: Path) -> str:
    study = open_study(storage_path(logs, tuning, variant, env), study_name(tuning, variant, env))
    trials = [] if study is None else study.trials
    states = {state: sum(t.state.name == state for t in trials) for state in ("COMPLETE", "PRUNED", "FAIL", "RUNNING")}
    values = [t.value for t in trials if t.state.name == "COMPLETE" and t.value is not None]
    best = f", best {max(values):.4g}" if values else ""
    counts = ", ".join(f"{n} {state.lower()}" for state, n in states.items() if n)
    return f"{variant.label} {env}: {counted_trials(study)}/{tuning.trials} trials ({counts or 'none yet'}){best}"


def run_tuning(
    tuning: Tuning,
    logs: Path = LOGS,
    workers: int | None = None,
    labels: list[str] | None = None,
    dry_run: bool = False,
    records_dir: Path = RECORDS,
) -> int:
    """Run or resume each (variant, env) study of the tuning with ``workers`` processes; 0 if all reached their
    trial count. A study with a committed record but no journal (a fresh checkout) is first rebuilt from its record
    (:func:`restored_trials`)."""
    workers = workers or tuning.workers
    if workers > grid.usable_cpus():
        raise StudyError(f"--workers {workers}: more than the {grid.usable_cpus()} CPUs (CPU times would measure the load)")
    unknown = sorted(set(labels or ()) - {v.label for v in tuning.variants})
    _require(not unknown, f"tuning {tuning.name!r}", f"no variants {unknown} (known: {[v.label for v in tuning.variants]})")
    status = 0
    for variant, env in tuning.pairs():
        if labels and variant.label not in labels:
            continue
        storage = storage_path(logs, tuning, variant, env)
        study = open_study(storage, study_name(tuning, variant, env))
        record = committed_record(tuning, variant, env, records_dir) if study is None else None
        invocations = (record or grid.read_json(storage.with_suffix(".json")) or {}).get("invocations", [])
        if record is not None or counted_trials(study) < tuning.trials:
            # a rebuild replays the record under the file's bounds, a resume starts workers with them
            check_bounds_unchanged(tuning, variant, env, invocations)
        if record is not None:
            trials = restored_trials(tuning, variant, env, record)  # (a dry run checks that the record replays too)
            if dry_run:
                print(f"{variant.label} {env}: its journal would be rebuilt from its record")
            else:
                write_restored_study(tuning, variant, env, logs, trials, invocations)
            done = sum(trial.state.name in COUNTED for trial in trials)
        else:
            done = counted_trials(study)
        if done >= tuning.trials:
            print(f"{variant.label} {env}: {done}/{tuning.trials} trials, done")
            continue
        # no more workers than trials left (each starts a trial once it has counted too few); new seeds on a resume,
        # so that the samplers do not replay their first draws
        count = min(workers, tuning.trials - done)
        commands = [worker_command(tuning, variant, env, logs, i, seed=1000 * done + i) for i in range(1, count + 1)]
        if dry_run:
            print("\n".join(" ".join(command) for command in commands))
            continue
        status = max(status, run_workers(tuning, variant, env, logs, commands))
    return status


def run_workers(tuning: Tuning, variant: Variant, env: str, logs: Path, commands: list[list[str]]) -> int:
    storage = storage_path(logs, tuning, variant, env)
    storage.parent.mkdir(parents=True, exist_ok=True)
    note_invocation(storage.with_suffix(".json"), commands)
    environment = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    processes: list[subprocess.Popen] = []
    try:
        for i, command in enumerate(commands, start=1):
            with open(storage.with_suffix("").with_name(f"{storage.stem}_worker{i}.txt"), "a") as log:
                processes.append(subprocess.Popen(command, cwd=REPO, stdout=log, stderr=subprocess.STDOUT, env=environment))
        print(f"[{time.strftime('%H:%M:%S')}] {variant.label} {env}: {len(commands)} workers, logs beside {storage}")
        while any(process.poll() is None for process in processes):
            for _ in range(int(STATUS_EVERY)):
                if all(process.poll() is not None for process in processes):
                    break
                time.sleep(1.0)
            print(f"[{time.strftime('%H:%M:%S')}] {progress(tuning, variant, env, logs)}", flush=True)
    except KeyboardInterrupt:
        # Ctrl-C reached the workers too: Optuna fails their running trials and writes the journal; give them the
        # time to, then stop what is left (a resume fails stale trials by their heartbeat)
        stop(processes)
        raise
    failed = [i for i, process in enumerate(processes, start=1) if process.returncode != 0]
    if failed:
        print(f"{variant.label} {env}: worker(s) {failed} exited with an error; see their logs", file=sys.stderr)
    return 1 if failed or counted_trials(open_study(storage, study_name(tuning, variant, env))) < tuning.trials else 0


def stop(processes: list[subprocess.Popen], grace: float = 30.0) -> None:
    """Wait up to ``grace`` seconds for interrupted workers to end, then terminate and at last kill the others."""
    deadline = time.monotonic() + grace
    for process in processes:
        try:
            process.wait(timeout=max(deadline - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def committed_record(tuning: Tuning, variant: Variant, env: str, records_dir: Path = RECORDS) -> dict[str, Any] | None:
    path = records_dir / tuning.name / f"{pair_id(variant, env)}.json"
    return records.read_record(path, SCHEMA) if path.is_file() else None


def check_bounds_unchanged(tuning: Tuning, variant: Variant, env: str, invocations: list[dict[str, Any]]) -> None:
    """Refuse to resume a study whose recorded workers ran with other bounds than the tuning file gives now."""
    now = dict(tuning.bounds_of(variant))
    started = [dict(worker_bounds(worker)) for worker in recorded_workers(invocations)]
    if other := [bounds for bounds in started if bounds != now]:
        raise StudyError(
            f"tuning {tuning.name!r}: {variant.label} on {env} was started with other bounds ({other[0]}) than the "
            f"file's {now}: Optuna would mix the two spaces (restore them, or tune under another name)"
        )


def restored_trials(tuning: Tuning, variant: Variant, env: str, record: dict[str, Any]) -> list[Any]:
    """The trials of a (variant, env) study's record as Optuna trials, to rebuild a study whose journal is gone (a
    fresh checkout, another machine): each with its number, parameters, intermediate values, value, state and
    duration; a trial that was running is failed, as its heartbeat would have had it.

    Optuna needs each parameter's distribution, which a record does not keep: the sampler, replayed on the recorded
    values under the tuning's bounds (which the caller checks against the recorded workers'), gives them and its user
    attributes. ``StudyError`` if it no longer draws those values (the study would mix two search spaces), or if the
    record is of another algorithm or has gaps in its trial numbers. The action dimension the sampler is told is the
    env's as made without the entry's ``env_kwargs`` (only NPG's ``target_kl`` range depends on it)."""
    import datetime

    import gymnasium as gym
    import optuna
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER
    from stable_baselines3.common.preprocessing import get_action_dim

    from sb3_pgx.samplers import SearchBound, offline_additional_args, replay_trial
    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    where = f"record of {variant.label} on {env}"
    _require(record["algo"] == variant.algo, where, f"of algorithm {record['algo']!r}, the tuning's is {variant.algo!r}")
    numbers = sorted(trial["number"] for trial in record["trials"])
    _require(numbers == list(range(len(numbers))), where, f"trial numbers {numbers} are not 0 to {len(numbers) - 1}")
    bounds = {name: SearchBound.parse(text) for name, text in tuning.bounds_of(variant)}
    probe = gym.make(env)
    space = probe.action_space
    # (as the zoo and our command line tell the sampler: a Box's first dimension, SB3's action dimension otherwise)
    n_actions = space.shape[0] if isinstance(space, gym.spaces.Box) else get_action_dim(space)
    probe.close()
    end = datetime.datetime.now()
    trials = []
    for trial in sorted(record["trials"], key=lambda trial: trial["number"]):
        params = trial["params"]
        # rl-zoo3's HER sampler draws goal_selection_strategy only when the entry's replay buffer is HER's
        extra = offline_additional_args("goal_selection_strategy" in params)
        try:
            distributions, user_attrs = replay_trial(
                HYPERPARAMS_SAMPLER[variant.algo], params, bounds, n_actions, params.get("n_envs", 1), extra
            )
        except ValueError as error:
            raise StudyError(f"{where}: trial {trial['number']}: {error}") from None
        state = optuna.trial.TrialState.FAIL if trial["state"] == "RUNNING" else optuna.trial.TrialState[trial["state"]]
        seconds = trial.get("seconds") or 0.0
        trials.append(
            optuna.trial.FrozenTrial(
                number=trial["number"],
                state=state,
                value=None if state == optuna.trial.TrialState.FAIL else trial["value"],
                values=None,
                datetime_start=end - datetime.timedelta(seconds=seconds),
                datetime_complete=end,
                params=params,
                distributions=distributions,
                user_attrs=user_attrs,
                system_attrs={},
                intermediate_values={int(step): value for step, value in trial["intermediate"]},
                trial_id=trial["number"],
            )
        )
    return trials


def write_restored_study(
    tuning: Tuning, variant: Variant, env: str, logs: Path, trials: list[Any], invocations: list[dict[str, Any]]
) -> None:
    """Write the journal of ``trials`` (and the invocations beside it) whole or not at all: into a temporary file
    renamed over the journal's path, so that an error or Ctrl-C midway never leaves a part of the study for the next
    run to take for the whole."""
    import optuna

    storage = storage_path(logs, tuning, variant, env)
    storage.parent.mkdir(parents=True, exist_ok=True)
    partial = storage.with_name(f"{storage.name}.rebuilding")
    partial.unlink(missing_ok=True)
    try:
        journal = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(partial)))
        study = optuna.create_study(study_name=study_name(tuning, variant, env), storage=journal, direction="maximize")
        study.add_trials(trials)
        grid.write_json(storage.with_suffix(".json"), {"invocations": invocations})
        os.replace(partial, storage)
    finally:
        partial.unlink(missing_ok=True)
    print(f"{variant.label} {env}: journal rebuilt from its record ({progress(tuning, variant, env, logs)})")


def recorded_workers(invocations: list[dict[str, Any]]) -> list[list[str]]:
    return [worker for invocation in invocations for worker in invocation.get("workers", [])]


def started_bounds(invocations: list[dict[str, Any]]) -> tuple[tuple[str, str], ...] | None:
    """The bounds the study's workers ran with, as recorded (every start has the same: a resume refuses others);
    ``None`` before any worker started."""
    workers = recorded_workers(invocations)
    return worker_bounds(workers[0]) if workers else None


def worker_bounds(command: list[str]) -> tuple[tuple[str, str], ...]:
    """The ``--bound=NAME=TEXT`` arguments of a recorded worker command, as a tuning's ``bounds``."""
    pairs = [arg.removeprefix("--bound=").partition("=") for arg in command if arg.startswith("--bound=")]
    return tuple((name, text) for name, _, text in pairs)


def note_invocation(path: Path, commands: list[list[str]]) -> None:
    """Keep when, from which commit, with which software and with which worker commands (from the repository's root,
    no interpreter path) a study was (re)started, beside its journal."""
    notes = grid.read_json(path) or {"invocations": []}
    software = grid.software_versions()
    commit = software.pop("commit")
    workers = [grid.portable_args(command) for command in commands]
    notes["invocations"].append(
        {"date": time.strftime("%Y-%m-%dT%H:%M:%S"), "commit": commit, "software": software, "workers": workers}
    )
    grid.write_json(path, notes)


# ---------------------------------------------------------------------------------------------------------- records
def build_record(tuning: Tuning, variant: Variant, env: str, logs: Path) -> dict[str, Any] | None:
    """The record of one (variant, env) study: its settings, provenance and every trial (``None``: no study yet)."""
    storage = storage_path(logs, tuning, variant, env)
    study = open_study(storage, study_name(tuning, variant, env))
    if study is None:
        return None
    invocations = (grid.read_json(storage.with_suffix(".json")) or {}).get("invocations", [])
    trials = []
    for trial in study.trials:
        seconds = trial.duration.total_seconds() if trial.duration is not None else None
        trials.append(
            {
                "number": trial.number,
                "state": trial.state.name,
                "value": trial.value,
                "params": trial.params,
                "intermediate": sorted(trial.intermediate_values.items()),
                "seconds": seconds,
            }
        )
    return records.compact(
        {
            "schema": SCHEMA,
            "tuning": tuning.name,
            "variant": variant.label,
            "algo": variant.algo,
            "env": env,
            "hyperparams_file": variant.hyperparams,
            "overrides": variant.overrides_for(env),
            "budget": tuning.budget,
            "evaluations": tuning.evaluations,
            "eval_episodes": tuning.eval_episodes,
            "sampler": tuning.sampler,
            "pruner": tuning.pruner,
            "bounds": dict(bounds if (bounds := started_bounds(invocations)) is not None else tuning.bounds_of(variant)),
            "invocations": invocations,
            "trials": trials,
        }
    )


def collect(tuning: Tuning, logs: Path = LOGS, records_dir: Path = RECORDS) -> list[Path]:
    written = []
    for variant, env in tuning.pairs():
        record = build_record(tuning, variant, env, logs)
        if record is not None:
            path = records_dir / tuning.name / f"{pair_id(variant, env)}.json"
            path.parent.mkdir(parents=True, exist_ok=True)
            records.write_record(path, record)
            written.append(path)
    return written


def load_records(tuning: Tuning, records_dir: Path = RECORDS) -> list[dict[str, Any]]:
    loaded = [committed_record(tuning, variant, env, records_dir) for variant, env in tuning.pairs()]
    return [record for record in loaded if record is not None]


# ---------------------------------------------------------------------------------------------------------- report
def budget_trials(record: dict[str, Any], trials: int) -> list[dict[str, Any]]:
    """The trials within the budget: the first ``trials`` completed or pruned ones by number (two workers that end
    together may both have started one more; failed trials are not counted, as rl-zoo3 does not)."""
    counted = sorted((t for t in record["trials"] if t["state"] in COUNTED), key=lambda t: t["number"])
    return counted[:trials]


def best_trial(record: dict[str, Any], trials: int) -> dict[str, Any] | None:
    """The best completed trial within the budget (the earliest of equal values)."""
    complete = [t for t in budget_trials(record, trials) if t["state"] == "COMPLETE" and t["value"] is not None]
    return max(complete, key=lambda t: (t["value"], -t["number"])) if complete else None


def zoo_value(value: Any) -> str:
    """A keyword's value as rl-zoo3 reads it back from a hyperparameter file: YAML scalars (``null``, ``true``, full
    float precision, ``!!float`` where YAML would read an exponent as a string), and inside a ``policy_kwargs``
    string Python (``dict(...)``, classes of ``torch.nn`` as ``nn.Name``)."""
    if isinstance(value, dict):
        return '"' + _python(value) + '"'
    if value is None or isinstance(value, bool):
        return yaml.safe_dump(value).removesuffix("\n...\n").strip()
    if isinstance(value, float):
        text = repr(value)
        return f"!!float {text}" if "e" in text and "." not in text.split("e")[0] else text
    return _python(value)


def _python(value: Any) -> str:
    if isinstance(value, dict):
        return "dict(" + ", ".join(f"{key}={_python(item)}" for key, item in value.items()) + ")"
    if isinstance(value, list):
        return "[" + ", ".join(_python(item) for item in value) + "]"
    if isinstance(value, type):
        return f"nn.{value.__name__}" if value.__module__.startswith("torch.nn") else value.__name__
    return repr(value)


def entry_lines(record: dict[str, Any], trial: dict[str, Any]) -> list[str]:
    """The best trial's keywords as a hyperparameter-file entry (the algorithm's converter in rl-zoo3's registry)."""
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER

    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    keywords = HYPERPARAMS_CONVERTER[record["algo"]](dict(trial["params"]))
    base = record["hyperparams_file"] or "the bundled file"
    lines = [f"{record['env']}:  # trial {trial['number']}, over the entry of {base}"]
    for key in sorted(keywords):
        note = "  # updates the entry's" if key == "policy_kwargs" else ""
        lines.append(f"  {key}: {zoo_value(keywords[key])}{note}")
    return lines


def best_so_far(record: dict[str, Any], trials: int) -> list[float]:
    best, curve = -math.inf, []
    for trial in budget_trials(record, trials):
        if trial["state"] == "COMPLETE" and trial["value"] is not None:
            best = max(best, trial["value"])
        curve.append(best)
    return curve


def plot(tuning: Tuning, env: str, env_records: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(6, 3.5))
    for record in env_records:
        curve = best_so_far(record, tuning.trials)
        axes.step(
            range(1, len(curve) + 1), [c if c > -math.inf else math.nan for c in curve], where="post", label=record["variant"]
        )
    axes.set(xlabel="trial (completed or pruned)", ylabel="best value so far", title=f"{tuning.name}: {env}")
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=80, metadata={"Software": None})
    plt.close(figure)


def workers_of(record: dict[str, Any]) -> str:
    """How many workers filled the study: per start, as recorded."""
    counts = [len(i["workers"]) for i in record["invocations"] if "workers" in i]
    return " + ".join(map(str, counts)) if counts else "—"


def bounds_text(bounds: tuple[tuple[str, str], ...]) -> str:
    return ", ".join(f"`{parameter}` in `{text}`" for parameter, text in bounds)


def render(tuning: Tuning, tuning_records: list[dict[str, Any]], out: Path) -> list[str]:
    lines = [f"# {tuning.title}", ""]
    lines.append(
        f"Tuning `{tuning.name}` (`benchmarks/tunings/{tuning.name}.yml`), built from its records by "
        f"`python -m benchmarks report {tuning.name}`. Every variant: {tuning.trials} trials of {tuning.budget:,} steps "
        f"(completed or pruned; extra trials that workers ending together started are listed, not counted), "
        f"{tuning.evaluations} evaluations of {tuning.eval_episodes} episodes per trial (the value is the last one's "
        f"mean return), rl-zoo3's `{tuning.sampler}` sampler and `{tuning.pruner}` pruner, the workers of each start on "
        "one journal file. The searched spaces are the samplers' of `sb3_pgx.samplers` (rl-zoo3's for its own "
        "algorithms)"
        + (", with " + bounds_text(tuning.bounds) + " (`--bound`)." if tuning.bounds else ".")
        + "".join(
            f" Variant `{label}` has bounds of its own (replacing the file's on the same parameter): {bounds_text(bounds)}."
            for label, bounds in tuning.variant_bounds
            if bounds
        )
    )
    header = (
        "| variant | trials | complete | pruned | failed | extra | best value | median of complete | trial hours | workers |"
    )
    for env in tuning.envs:
        env_records = [r for r in tuning_records if r["env"] == env]
        lines += ["", f"## {env}", ""]
        if not env_records:
            lines.append("No trials recorded yet.")
            continue
        lines += [header, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for record in env_records:
            counted = budget_trials(record, tuning.trials)
            count = {state: sum(t["state"] == state for t in counted) for state in COUNTED}
            failed = sum(t["state"] == "FAIL" for t in record["trials"])
            extra = sum(t["state"] in COUNTED for t in record["trials"]) - len(counted)
            values = sorted(t["value"] for t in counted if t["state"] == "COMPLETE" and t["value"] is not None)
            best = f"{values[-1]:.4g}" if values else "—"
            median = f"{(values[(len(values) - 1) // 2] + values[len(values) // 2]) / 2:.4g}" if values else "—"
            hours = sum(t["seconds"] or 0.0 for t in record["trials"]) / 3600
            short = "" if len(counted) >= tuning.trials else " (unfinished)"
            lines.append(
                f"| {record['variant']} | {len(counted)}{short} | {count['COMPLETE']} | {count['PRUNED']} | {failed} "
                f"| {extra} | {best} | {median} | {hours:.2f} | {workers_of(record)} |"
            )
        path = out / f"tuning_{tuning.name}_{slug(env)}.png"
        plot(tuning, env, env_records, path)
        lines += ["", f"![best value so far]({path.name})", ""]
        for record in env_records:
            trial = best_trial(record, tuning.trials)
            if trial is not None:
                lines += [f"Best trial of `{record['variant']}` ({record['algo']}, value {trial['value']:.4g}):", ""]
                lines += ["```yaml", *entry_lines(record, trial), "```", ""]
    lines += ["## Provenance", ""]
    for record in tuning_records:
        commits = sorted({i["commit"] for i in record["invocations"]})
        lines.append(f"- `{record['variant']}` on {record['env']}: commit {', '.join(commits) or 'unknown'}")
    return [re.sub(r"\s+$", "", line) for line in lines]


def report_tuning(tuning: Tuning, out: Path, records_dir: Path = RECORDS) -> Path:
    """Write ``<out>/tuning_<name>.md`` and its plots from the tuning's records; the report's path."""
    tuning_records = load_records(tuning, records_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"tuning_{tuning.name}.md"
    path.write_text("\n".join(render(tuning, tuning_records, out)) + "\n")
    return path


def check_tuning(tuning: Tuning, results: Path, records_dir: Path = RECORDS) -> str:
    """'' if the committed report of the tuning equals its rebuild from the committed records, else why not."""
    import tempfile

    if not load_records(tuning, records_dir):
        return f"cannot rebuild: no records committed in benchmarks/records/tunings/{tuning.name}"
    with tempfile.TemporaryDirectory(prefix=f"tuning_{tuning.name}_") as tmp:
        report_tuning(tuning, Path(tmp), records_dir)
        return grid.rebuild_problem(Path(tmp), results)
