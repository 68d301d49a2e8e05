"""Run a benchmark grid: every (algo, env, seed) is one ``python -m sb3_pgx train`` subprocess.

Example::

    python benchmarks/run.py --name lunar --algos ppg ppo --envs LunarLander-v3 --seeds 0 1 2 \\
        --n-timesteps 1000000 --eval-freq 25000 --eval-episodes 10 --jobs 2 -- --device cpu

Everything after ``--`` is passed to every ``train`` command unchanged (e.g. ``--n-eval-envs 5``, ``-params n_envs:8``).

Notes on what rl-zoo3 does with the flags we pass (rl_zoo3 2.x, ``exp_manager.py``):

* ``--eval-freq F`` is in *total* environment steps: the zoo divides it by ``n_envs`` (``max(F // n_envs, 1)``) before
  giving it to SB3's ``EvalCallback``, which counts vectorised ``step()`` calls. So we pass ``F`` unchanged and the
  evaluations happen every ``(F // n_envs) * n_envs`` steps (exactly ``F`` when ``n_envs`` divides it).
* Evaluation is deterministic except on Atari and MiniGrid envs, uses ``--n-eval-envs`` envs (default 1) and
  ``--eval-episodes`` episodes, and is saved to ``<exp>/evaluations.npz`` (``timesteps`` = total env steps).
* Training envs are wrapped in ``Monitor`` writing ``<exp>/<rank>.monitor.csv`` (one file per training env).
* To stop a long grid without losing the runs in flight, create ``<logs>/<name>/STOP``: the runner starts no new run,
  waits for the running ones, and exits with code 3; remove the file to resume.
* The zoo catches ``KeyboardInterrupt`` during ``learn()`` and saves the model with exit code 0, so a run is only
  marked done when the saved model really holds ``n_timesteps`` steps. Subprocesses are started in their own session
  so that Ctrl-C reaches only this runner, which then stops them with SIGTERM.
"""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import IO, Any, NamedTuple

import grid
import numpy as np
from grid import RunSpec, children_cpu_seconds, usable_cpus
from ray_backend import RayRun

DEFAULT_LOGS = Path(__file__).resolve().parent / "logs"
#: Seconds given to an interrupted training subprocess to exit after SIGTERM before SIGKILL.
KILL_GRACE = 10.0
AFTER_RUN_LOG = "after_run.log"  # in a run folder: the output of the --after-run script
AFTER_RUN_PROBLEM = "after-run script"  # how a failed.json's problem starts when only the after-run step failed
AFTER_RUN_TIMEOUT = 1800.0  # seconds
STOP_FILE = "STOP"  # in the grid folder: start no new runs (let the running ones finish)
STOPPED = 3  # exit code of a grid stopped by STOP_FILE
#: Seconds between samples of the machine's load average while runs are in flight (recorded per run).
LOAD_SAMPLE_EVERY = 5.0


class TrainingOutcome(NamedTuple):
    """What a training subprocess left behind, and why it is not a complete run ('' when it is)."""

    exp_dir: Path | None
    config: dict[str, Any]
    n_timesteps: int | None
    trained: int | None
    timesteps: np.ndarray
    returns: np.ndarray
    problem: str


@dataclass
class ActiveRun:
    """A training subprocess started by this runner."""

    spec: RunSpec
    folder: Path
    command: list[str]
    process: subprocess.Popen | RayRun
    log: IO[bytes]
    started_at: str
    started: float = field(default_factory=time.monotonic)
    cpu_seconds: float | None = None  # set when the subprocess is reaped (see reap)
    load_samples: list[float] = field(default_factory=list)  # 1-minute load averages sampled while it ran
    trained_timesteps: int | None = None  # of a Ray task (its model stays on the node); else read from the model
    cpu_count: int | None = None  # of the node a Ray task ran on; else this machine's
    training_wall: float | None = None  # seconds from start until the training subprocess was reaped
    after: subprocess.Popen | None = None  # the --after-run script on the trained run, while it runs
    after_started: float = 0.0
    after_problem: str = ""  # what went wrong in the after-run step ('' when it succeeded)
    outcome: TrainingOutcome | None = None  # what training left, read once when it was reaped


def now_iso() -> str:
    return datetime.now().astimezone().isoformat(timespec="seconds")


def fmt_duration(seconds: float) -> str:
    """``42s``, ``3m05s``, ``2h07m``."""
    seconds = round(seconds)
    if seconds < 60:
        return f"{seconds}s"
    if seconds < 3600:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"


def log(message: str) -> None:
    print(f"[{datetime.now():%H:%M:%S}] {message}", flush=True)


# ---------------------------------------------------------------------------------------------------------------------
# Command line


def split_extra_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """Split ``argv`` at the first ``--``: (runner arguments, extra arguments for every zoo ``train``)."""
    if "--" in argv:
        index = argv.index("--")
        return argv[:index], argv[index + 1 :]
    return argv, []


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    own, extra = split_extra_args(argv)
    parser = argparse.ArgumentParser(
        description="Run an (algos x envs x seeds) grid of `python -m sb3_pgx train` subprocesses (resumable).",
        epilog="Arguments after `--` are appended to every train command.",
    )
    parser.add_argument("--name", required=True, help="grid name: runs go to <logs>/<name>/")
    parser.add_argument("--algos", nargs="+", required=True, help="zoo algorithm keys, e.g. ppg ppo")
    parser.add_argument("--envs", nargs="+", required=True, help="Gymnasium env ids")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument(
        "--n-timesteps", type=int, default=None, help="training budget per run (default: the hyperparameter file's)"
    )
    parser.add_argument(
        "--budget", nargs="+", default=[], metavar="ENV=N", help="per-env training budget, overrides --n-timesteps"
    )
    parser.add_argument(
        "--conf", nargs="+", default=[], metavar="ALGO=PATH", help="per-algo hyperparameter file (zoo --conf-file)"
    )
    parser.add_argument(
        "--variant",
        nargs="+",
        default=[],
        metavar="LABEL=ALGO[:PATH]",
        help="a run label (use it in --algos) that trains zoo algo ALGO with hyperparameter file PATH (without PATH: "
        "the file `train` picks, ours or rl-zoo3's)",
    )
    parser.add_argument(
        "--params",
        nargs="+",
        default=[],
        metavar="LABEL[@ENV]=OVERRIDES",
        help="zoo --hyperparams overrides of one label's runs: whitespace-separated KEY:VALUE, VALUE a Python "
        "expression as for the zoo, e.g. \"k4=n_folds:4 fold_aggregation:'gradient'\"; LABEL@ENV=... adds overrides "
        "for that env's runs only (after the label's own)",
    )
    parser.add_argument("--eval-freq", type=int, default=25000, help="evaluate every this many *total* env steps")
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2, help="runs executed in parallel")
    parser.add_argument("--threads", type=int, default=1, help="torch (and OpenMP/MKL) threads per run; <=0: default")
    parser.add_argument(
        "--oversubscribe",
        action="store_true",
        help="allow --jobs x --threads above the CPU count (CPU-time ratios measured so are unreliable)",
    )
    parser.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="local: subprocesses on this machine; ray: one Ray task per run, --threads CPUs each (needs `ray`)",
    )
    parser.add_argument(
        "--ray-address", default=None, help="a running Ray cluster (default: start a local one with --jobs x --threads CPUs)"
    )
    parser.add_argument("--logs", type=Path, default=DEFAULT_LOGS)
    parser.add_argument(
        "--records",
        type=Path,
        default=DEFAULT_LOGS.parent / "records",
        help="committed run records: a run recorded there counts as done (default benchmarks/records; '' for none)",
    )
    parser.add_argument("--status-every", type=float, default=300.0, help="seconds between progress reports (0: never)")
    parser.add_argument(
        "--after-run",
        default="",
        metavar="'SCRIPT ARGS'",
        help="a script of benchmarks/ (and its arguments) to run after each finished run, with the run folder last,"
        " while the other runs go on (its run's slot stays taken); a failure marks the run failed",
    )
    parser.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    args = parser.parse_args(own)
    if args.jobs < 1:
        parser.error("--jobs must be >= 1")
    problem = oversubscription(args.jobs, args.threads, usable_cpus()) if args.ray_address is None else ""
    if problem and not (args.oversubscribe or args.dry_run):
        parser.error(f"{problem}; lower --jobs or --threads, or pass --oversubscribe")
    try:
        args.budget = {env: int(float(n)) for env, n in (item.split("=", 1) for item in args.budget)}
        args.conf = {algo: str(Path(path).resolve()) for algo, path in (item.split("=", 1) for item in args.conf)}
        args.params = {label: rest.split() for label, rest in (item.split("=", 1) for item in args.params)}
        args.variant = {label: variant_algo_and_file(rest) for label, rest in (v.split("=", 1) for v in args.variant)}
    except ValueError:
        parser.error(
            "--budget takes ENV=N, --conf takes ALGO=PATH, --variant takes LABEL=ALGO[:PATH] and --params LABEL=OVERRIDES"
        )
    if args.after_run and args.backend == "ray":
        # a Ray task's model stays on its node (only records come back), so the driver has nothing to evaluate
        parser.error("--after-run needs the local backend: the Ray backend does not bring the trained models back")
    if unknown := sorted({key.partition("@")[0] for key in args.params} - set(args.algos)):
        parser.error(f"--params for label(s) not in --algos: {', '.join(unknown)}")
    if args.params and {"-params", "--hyperparams"} & set(extra):
        # the zoo keeps only the last --hyperparams: the label's overrides would be silently dropped
        parser.error("--params cannot be combined with -params/--hyperparams after `--`: put them in --params")
    args.logs = args.logs.resolve()
    args.records = args.records.resolve() if str(args.records) not in ("", ".") else None
    return args, extra


def grid_specs(algos: list[str], envs: list[str], seeds: list[int]) -> list[RunSpec]:
    """All runs, seed-major: the first seed of every (env, algo) pair runs first, so early results cover all pairs."""
    specs = [RunSpec(algo, env, seed) for seed in seeds for env in envs for algo in algos]
    return list(dict.fromkeys(specs))  # drop duplicates, keep order


def run_params(spec: RunSpec, args: argparse.Namespace) -> list[str]:
    """The zoo ``--hyperparams`` overrides of one run: its label's, then its label's for its env."""
    return [*args.params.get(spec.algo, []), *args.params.get(f"{spec.algo}@{spec.env}", [])]


def requested_budget(spec: RunSpec, args: argparse.Namespace) -> int | None:
    """The steps the study (``--budget``) or ``-n`` asks of the run; ``None``: its entry's ``n_timesteps``."""
    return args.budget.get(spec.env, args.n_timesteps)


def run_budget(spec: RunSpec, args: argparse.Namespace, config: dict[str, Any]) -> int | None:
    """The steps the run trains for: :func:`requested_budget`, else the ``n_timesteps`` of rl-zoo3's ``config.yml``."""
    requested = requested_budget(spec, args)
    return requested if requested is not None else _as_int(config.get("n_timesteps"))


def train_command(spec: RunSpec, folder: Path, args: argparse.Namespace, extra: list[str]) -> list[str]:
    """The zoo ``train`` command of one run (no ``-P``: no progress bar in a log file)."""
    algo, conf = args.variant.get(spec.algo, (spec.algo, args.conf.get(spec.algo)))
    command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", algo, "--env", spec.env]
    command += ["--seed", str(spec.seed), "-f", str(folder)]
    budget = requested_budget(spec, args)
    if budget is not None:
        command += ["-n", str(budget)]
    if conf is not None:
        command += ["--conf-file", conf]
    command += ["--eval-freq", str(args.eval_freq), "--eval-episodes", str(args.eval_episodes)]
    command += ["--num-threads", str(args.threads)]
    command += ["--log-formats", "stdout", "csv"]  # progress.csv: the train/* scalars, for reports (not the printed tables)
    if params := run_params(spec, args):  # one variant of a shared hyperparameter file (e.g. K = 4 of a K-fold grid)
        command += ["--hyperparams", *params]
    return command + extra


def variant_algo_and_file(text: str) -> tuple[str, str | None]:
    """``ALGO:PATH`` -> (ALGO, absolute PATH); ``ALGO`` -> (ALGO, None)."""
    algo, _, path = text.partition(":")
    return algo, str(Path(path).resolve()) if path else None


def oversubscription(jobs: int, threads: int, cpus: int) -> str:
    """Why ``jobs`` runs of ``threads`` threads each (<= 0: torch's default, one per CPU) oversubscribe ``cpus`` CPUs
    ('' when they fit). With more threads than cores, the runs' CPU times (and so every CPU-time ratio) grow with the
    contention, not with the algorithm."""
    per_run = threads if threads > 0 else cpus
    if jobs * per_run <= cpus:
        return ""
    return f"--jobs {jobs} x {per_run} thread(s) per run = {jobs * per_run} threads on {cpus} CPU(s)"


def load_summary(samples: list[float]) -> dict[str, float] | None:
    """Mean and maximum of the 1-minute load averages sampled while a run was in flight (None: no sample)."""
    if not samples:
        return None
    return {"mean": round(sum(samples) / len(samples), 2), "max": round(max(samples), 2), "samples": len(samples)}


def child_environment(threads: int) -> dict[str, str]:
    """Environment of a training subprocess: also cap OpenMP/MKL threads so parallel jobs do not oversubscribe."""
    env = dict(os.environ)
    if threads > 0:
        for variable in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            env.setdefault(variable, str(threads))
    return env


# ---------------------------------------------------------------------------------------------------------------------
# One run


def start_run(spec: RunSpec, args: argparse.Namespace, extra: list[str]) -> ActiveRun:
    """Clean the run folder, record ``run.json`` and start the training subprocess."""
    folder = grid.run_dir(args.logs, args.name, spec)
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    command = train_command(spec, folder, args, extra)
    started_at = now_iso()
    grid.write_json(folder / grid.RUN_FILE, run_record(spec, command, started_at, args, extra))
    log_file = (folder / grid.LOG_FILE).open("wb")
    if args.backend == "ray":
        ray_run = RayRun.submit(command, folder, log_file, child_environment(args.threads), args.threads)
        return ActiveRun(spec=spec, folder=folder, command=command, process=ray_run, log=log_file, started_at=started_at)
    process = subprocess.Popen(
        command,
        stdout=log_file,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
        env=child_environment(args.threads),
        start_new_session=True,  # Ctrl-C in the terminal goes to the runner only (see module docstring)
    )
    return ActiveRun(spec=spec, folder=folder, command=command, process=process, log=log_file, started_at=started_at)


def run_record(spec: RunSpec, command: list[str], started_at: str, args: argparse.Namespace, extra: list[str]) -> dict:
    """What is run (written to ``run.json`` at start; also the first keys of ``done.json``/``failed.json``)."""
    return {
        **spec.to_dict(),
        "run_id": spec.run_id,
        "n_timesteps_requested": requested_budget(spec, args),
        "eval_freq": args.eval_freq,
        "eval_episodes": args.eval_episodes,
        "threads": args.threads,
        "extra_args": extra,
        "params": run_params(spec, args),
        "command": shlex.join(command),
        "argv": command,
        "started_at": started_at,
        "software": grid.software_versions(),
    }


def completion_problem(exit_code: int, n_timesteps: int | None, trained: int | None, n_evals: int, eval_freq: int) -> str:
    """Why a finished subprocess does not count as a complete run ('' when it does)."""
    if exit_code != 0:
        return f"exit code {exit_code}"
    if trained is None:
        return "no saved model"
    if n_timesteps is not None and trained < n_timesteps:
        return f"trained {trained} of {n_timesteps} steps (interrupted?)"
    if 0 < eval_freq <= trained and n_evals == 0:
        return "no evaluations.npz"
    return ""


def reap(active: ActiveRun, args: argparse.Namespace) -> bool:
    """Whether the run's subprocess has exited (and then its after-run step, if one runs); if so, record its CPU
    time.

    Children are reaped one at a time, so the growth of RUSAGE_CHILDREN across this ``poll`` is this run's CPU time:
    unlike wall-clock time it does not depend on what else shared the cores.
    """
    if active.after is not None:
        return after_run_finished(active, args)
    before = children_cpu_seconds()
    if active.process.poll() is None:
        return False
    active.training_wall = time.monotonic() - active.started
    if isinstance(active.process, RayRun):  # measured on the node that ran it
        result = active.process.result
        active.cpu_seconds = result.get("cpu_seconds")
        active.load_samples = result.get("load_samples") or active.load_samples
        active.trained_timesteps, active.cpu_count = result.get("trained_timesteps"), result.get("cpu_count")
        return True
    active.cpu_seconds = children_cpu_seconds() - before
    return True


def training_outcome(active: ActiveRun, exit_code: int, args: argparse.Namespace) -> TrainingOutcome:
    exp_dir = grid.experiment_dir(active.folder, active.spec.algo)
    config = grid.read_zoo_yaml(exp_dir, "config.yml")
    n_timesteps = run_budget(active.spec, args, config)
    trained = active.trained_timesteps if isinstance(active.process, RayRun) else grid.trained_timesteps(exp_dir)
    timesteps, returns = grid.load_evaluations(exp_dir)
    problem = completion_problem(exit_code, n_timesteps, trained, len(timesteps), args.eval_freq)
    return TrainingOutcome(exp_dir, config, n_timesteps, trained, timesteps, returns, problem)


def finish_run(active: ActiveRun, exit_code: int, args: argparse.Namespace, extra: list[str], interrupted: bool) -> dict:
    """Write ``done.json`` (complete run) or ``failed.json`` and return the record; the after-run step, if any, has
    run (``active.after_problem``)."""
    wall = active.training_wall if active.training_wall is not None else time.monotonic() - active.started
    active.log.close()
    # (as read when training ended: an after-run script may have changed the run folder since)
    outcome = active.outcome or training_outcome(active, exit_code, args)
    exp_dir, config, n_timesteps, trained, timesteps, returns, problem = outcome
    zoo_args = grid.read_zoo_yaml(exp_dir, "args.yml")
    n_envs = _as_int(config.get("n_envs", 1))
    problem = "interrupted" if interrupted else problem
    after_run_failed = not problem and bool(active.after_problem)
    problem = problem or active.after_problem
    record = {
        **run_record(active.spec, active.command, active.started_at, args, extra),
        "status": "failed" if problem else "done",
        "problem": problem,
        "exit_code": exit_code,
        "n_timesteps": n_timesteps,
        "trained_timesteps": trained,
        "wall_seconds": round(wall, 3),
        "cpu_seconds": round(active.cpu_seconds, 3) if active.cpu_seconds is not None else None,
        "steps_per_second": round(n_timesteps / wall, 2) if n_timesteps else None,
        "n_envs": n_envs,
        "effective_eval_freq": max(args.eval_freq // n_envs, 1) * n_envs if n_envs and args.eval_freq > 0 else None,
        "n_evaluations": len(timesteps),
        "final_eval_return": float(returns[-1]) if len(returns) else None,
        "hyperparams_file": zoo_args.get("conf_file"),
        "experiment_dir": str(exp_dir) if exp_dir else None,
        "cpu_count": active.cpu_count or usable_cpus(),
        "backend": args.backend,
        "load_average": load_summary(active.load_samples),
        "finished_at": now_iso(),
    }
    if problem:
        record["log_tail"] = log_tail(active.folder / (AFTER_RUN_LOG if after_run_failed else grid.LOG_FILE))
    grid.write_json(active.folder / (grid.FAILED_FILE if problem else grid.DONE_FILE), record)
    grid.archive_log(active.folder)
    return record


def start_after_process(folder: Path, args: argparse.Namespace) -> subprocess.Popen:
    """Start the ``--after-run`` script on a trained run's folder (its ``run.json`` and rl-zoo3's experiment folder
    are there; ``done.json`` is not yet), output in ``after_run.log``."""
    script, *script_args = args.after_run.split()
    command = [sys.executable, str(Path(__file__).resolve().parent / script), *script_args, str(folder)]
    with open(folder / AFTER_RUN_LOG, "w") as log_file:
        return subprocess.Popen(
            command,
            stdout=log_file,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=child_environment(args.threads),
            start_new_session=True,  # as the training subprocess: Ctrl-C goes to the runner only
        )


def after_run_problem(args: argparse.Namespace, exit_code: int | None) -> str:
    """'' for a successful after-run step, else the problem (``exit_code`` None: it ran out of time)."""
    script = args.after_run.split()[0]
    if exit_code is None:
        return f"{AFTER_RUN_PROBLEM} {script} ran out of its {AFTER_RUN_TIMEOUT:.0f} s (see {AFTER_RUN_LOG})"
    return "" if exit_code == 0 else f"{AFTER_RUN_PROBLEM} {script} exited with {exit_code} (see {AFTER_RUN_LOG})"


def start_after_run(active: ActiveRun, args: argparse.Namespace) -> None:
    """Run the after-run step of a trained run beside the other runs; its slot stays taken until the step ends."""
    active.after = start_after_process(active.folder, args)
    active.after_started = time.monotonic()


def after_run_finished(active: ActiveRun, args: argparse.Namespace) -> bool:
    """Whether the run's after-run step has ended (stopped if it ran out of ``AFTER_RUN_TIMEOUT``); sets its problem."""
    assert active.after is not None
    exit_code = active.after.poll()
    if exit_code is None:
        if time.monotonic() - active.after_started < AFTER_RUN_TIMEOUT:
            return False
        stop_process(active.after)
    active.after_problem = after_run_problem(args, exit_code)
    return True


def run_after(folder: Path, args: argparse.Namespace) -> str:
    """Run the ``--after-run`` script on a trained run's folder and wait for it; '' or the problem."""
    process = start_after_process(folder, args)
    try:
        exit_code: int | None = process.wait(timeout=AFTER_RUN_TIMEOUT)
    except subprocess.TimeoutExpired:
        stop_process(process)
        exit_code = None
    except BaseException:  # Ctrl-C, SIGTERM: the script is in its own session, so stop it here
        stop_process(process)
        raise
    return after_run_problem(args, exit_code)


def retry_after_runs(specs: list[RunSpec], args: argparse.Namespace) -> None:
    """Runs that trained but whose after-run step failed: run that step again instead of retraining them."""
    for spec in specs:
        folder = grid.run_dir(args.logs, args.name, spec)
        failed = grid.read_json(folder / grid.FAILED_FILE) if grid.run_status(folder) == "failed" else None
        if not failed or not str(failed.get("problem") or "").startswith(AFTER_RUN_PROBLEM):
            continue
        problem = run_after(folder, args)
        if problem:
            log(f"after-run again {spec.label()}: {problem}")
            continue
        done = {key: value for key, value in failed.items() if key != "log_tail"}
        grid.write_json(folder / grid.DONE_FILE, {**done, "status": "done", "problem": "", "after_run_retried": now_iso()})
        (folder / grid.FAILED_FILE).unlink()
        log(f"after-run again {spec.label()}: done (trained before, not retrained)")


def log_tail(path: Path, n_lines: int = 10) -> list[str]:
    """Last lines of a training log (kept in ``failed.json``)."""
    try:
        return path.read_text(errors="replace").splitlines()[-n_lines:]
    except OSError:
        return []


def _as_int(value: Any) -> int | None:
    try:
        return int(float(value))
    except (TypeError, ValueError):
        return None


def stop_process(process: subprocess.Popen | RayRun) -> int:
    """SIGTERM the subprocess' process group (it is a session leader), SIGKILL it if it does not exit in time; cancel
    a Ray task."""
    if isinstance(process, RayRun):
        return process.stop()
    for sig, timeout in ((signal.SIGTERM, KILL_GRACE), (signal.SIGKILL, None)):
        if process.poll() is not None:
            break
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            break
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            continue
    return process.wait()


# ---------------------------------------------------------------------------------------------------------------------
# The grid


def latest_eval(active: ActiveRun, args: argparse.Namespace) -> str:
    """The run's latest evaluation and about how long it has left of its :func:`run_budget`, at its pace up to that
    evaluation."""
    exp_dir = grid.experiment_dir(active.folder, active.spec.algo)
    timesteps, returns = grid.load_evaluations(exp_dir)
    if not len(timesteps):
        return "no evaluation yet"
    text = f"last eval @ {timesteps[-1]} steps: {returns[-1]:.1f}"
    budget = run_budget(active.spec, args, grid.read_zoo_yaml(exp_dir, "config.yml"))
    if exp_dir is not None and budget and 0 < timesteps[-1] < budget:
        since_eval = max(time.time() - (exp_dir / "evaluations.npz").stat().st_mtime, 0.0)
        until_eval = max(time.monotonic() - active.started - since_eval, 0.0)
        left = until_eval * (budget - timesteps[-1]) / timesteps[-1] - since_eval
        text += f", about {fmt_duration(max(left, 0.0))} left"
    return text


def describe_remaining(queued: list[RunSpec], running: list[ActiveRun], limit: int = 8) -> str:
    labels = [f"{a.spec.label()} (running)" for a in running] + [spec.label() for spec in queued]
    if not labels:
        return "nothing"
    shown = ", ".join(labels[:limit])
    return f"{len(labels)}: {shown}" + (f", ... (+{len(labels) - limit})" if len(labels) > limit else "")


def report_finished(record: dict, active: ActiveRun, queued: list[RunSpec], running: list[ActiveRun], counts: str) -> None:
    elapsed = fmt_duration(record["wall_seconds"])
    if record["status"] == "done":
        final = record["final_eval_return"]
        final_text = f", final eval {final:.1f}" if final is not None else ""
        log(f"done    {active.spec.label()} in {elapsed}, {record['steps_per_second']:.0f} steps/s{final_text} {counts}")
    else:
        where = AFTER_RUN_LOG if record["problem"].startswith(AFTER_RUN_PROBLEM) else grid.LOG_ARCHIVE
        log(f"FAILED  {active.spec.label()} after {elapsed}: {record['problem']} (see {active.folder / where})")
    log(f"        remaining {describe_remaining(queued, running)}")


def settings_changed(record: dict, spec: RunSpec, args: argparse.Namespace, extra: list[str]) -> list[str]:
    """Settings of a finished run (its ``done.json``) that differ from this invocation's."""
    current = {
        "n_timesteps_requested": requested_budget(spec, args),
        "eval_freq": args.eval_freq,
        "eval_episodes": args.eval_episodes,
        "extra_args": extra,
        "params": run_params(spec, args),
    }
    recorded = {"params": [], **record}  # runs recorded before --params existed had no overrides
    return [f"{key} {recorded.get(key)!r} -> {value!r}" for key, value in current.items() if recorded.get(key) != value]


def pending_runs(
    specs: list[RunSpec], args: argparse.Namespace, extra: list[str], say: Callable[[str], None] = log
) -> list[RunSpec]:
    """The runs without ``done.json`` in the logs and without a committed run record (``--records``, so that a
    fresh checkout resumes a study instead of retraining it); warn (through ``say``) about finished runs whose
    settings differ from the requested ones."""
    pending = []
    for spec in specs:
        folder = grid.run_dir(args.logs, args.name, spec)
        recorded = grid.read_json(args.records / args.name / f"{spec.run_id}.json") if args.records else None
        finished = grid.read_json(folder / grid.DONE_FILE) if grid.run_status(folder) == "done" else recorded
        failed = grid.read_json(folder / grid.FAILED_FILE) if grid.run_status(folder) == "failed" else None
        if finished is None and args.after_run and str((failed or {}).get("problem", "")).startswith(AFTER_RUN_PROBLEM):
            # trained, but its after-run step failed again: keep the trained model rather than train it again
            say(f"warning: {spec.label()} trained but its after-run step failed; see {folder}, delete it to retrain")
        elif finished is None:
            pending.append(spec)
        elif changed := settings_changed(finished, spec, args, extra):
            where = folder if grid.run_status(folder) == "done" else args.records / args.name / f"{spec.run_id}.json"
            say(f"warning: {spec.label()} is done with other settings ({'; '.join(changed)}); delete {where} to rerun it")
    return pending


def run_grid(specs: list[RunSpec], args: argparse.Namespace, extra: list[str]) -> int:
    """Run every spec not already done, ``args.jobs`` at a time; return the process exit code."""
    if args.after_run:
        try:
            retry_after_runs(specs, args)
        except KeyboardInterrupt:
            log("interrupted while running after-run steps again")
            return 130
    queued = pending_runs(specs, args, extra)
    n_skipped = len(specs) - len(queued)
    log(f"grid {args.name!r}: {len(specs)} runs, {n_skipped} done (skipped), {len(queued)} to run, {args.jobs} at once")
    running: list[ActiveRun] = []
    n_done = n_failed = 0
    grid_start = last_status = time.monotonic()
    last_load_sample = 0.0
    stop_file = grid.grid_dir(args.logs, args.name) / STOP_FILE
    stopping = False
    try:
        while queued or running:
            if queued and not stopping and stop_file.exists():
                stopping = True
                log(f"{stop_file} exists: starting none of the {len(queued)} queued run(s), waiting for {len(running)}")
            while queued and not stopping and len(running) < args.jobs:
                active = start_run(queued.pop(0), args, extra)
                active.load_samples.append(os.getloadavg()[0])  # every run has at least one sample
                running.append(active)
                log(f"start   {active.spec.label()} -> {active.folder / grid.LOG_FILE}")
            if running and time.monotonic() - last_load_sample >= LOAD_SAMPLE_EVERY:
                last_load_sample = time.monotonic()
                load = os.getloadavg()[0]
                for active in running:
                    if active.after is None:  # the load while it trained
                        active.load_samples.append(load)
            for active in [a for a in running if reap(a, args)]:
                if active.after is None:
                    active.outcome = training_outcome(active, active.process.returncode, args)
                    if args.after_run and not active.outcome.problem:
                        try:  # beside the other runs; the slot stays taken until it ends
                            start_after_run(active, args)
                            log(f"after   {active.spec.label()}: {args.after_run.split()[0]}")
                            continue
                        except OSError as error:
                            script = args.after_run.split()[0]
                            active.after_problem = f"{AFTER_RUN_PROBLEM} {script} could not start: {error}"
                running.remove(active)
                record = finish_run(active, active.process.returncode, args, extra, interrupted=False)
                n_done += record["status"] == "done"
                n_failed += record["status"] != "done"
                total_time = fmt_duration(time.monotonic() - grid_start)
                counts = f"[{n_skipped + n_done}/{len(specs)} done, {n_failed} failed, {total_time} since start]"
                report_finished(record, active, queued, running, counts)
            if args.status_every > 0 and running and time.monotonic() - last_status >= args.status_every:
                last_status = time.monotonic()
                for active in running:
                    elapsed = fmt_duration(time.monotonic() - active.started)
                    doing = f"after-run step for {fmt_duration(time.monotonic() - active.after_started)}"
                    log(f"running {active.spec.label()}: {elapsed}, {doing if active.after else latest_eval(active, args)}")
            if stopping and not running:
                break
            time.sleep(0.5)
    except KeyboardInterrupt:
        log(
            f"interrupted: stopping {len(running)} running run(s); those still training restart from scratch next time, "
            "trained ones only run their after-run step again"
        )
        for active in running:
            if active.training_wall is None:  # still training
                finish_run(active, stop_process(active.process), args, extra, interrupted=True)
                continue
            if active.after is not None and active.after.poll() is None:
                stop_process(active.after)
            step_wanted = args.after_run and not (active.outcome and active.outcome.problem)
            if step_wanted and (active.after is None or active.after.returncode != 0) and not active.after_problem:
                active.after_problem = f"{AFTER_RUN_PROBLEM} {args.after_run.split()[0]} interrupted"
            finish_run(active, active.process.returncode, args, extra, interrupted=False)
        return 130
    elapsed = fmt_duration(time.monotonic() - grid_start)
    if stopping:
        log(
            f"grid {args.name!r} stopped after {elapsed}: {n_done} done, {n_failed} failed, {len(queued)} not started "
            f"(remove {stop_file} to resume)"
        )
        return STOPPED
    log(f"grid {args.name!r} finished in {elapsed}: {n_done} done, {n_failed} failed")
    return 1 if n_failed else 0


def record_invocation(argv: list[str], specs: list[RunSpec], args: argparse.Namespace, extra: list[str]) -> None:
    """Append this invocation to ``grid.json`` (the report lists the exact runner commands used)."""
    folder = grid.grid_dir(args.logs, args.name)
    folder.mkdir(parents=True, exist_ok=True)
    data = grid.read_json(folder / grid.GRID_FILE) or {"name": args.name, "invocations": []}
    data["invocations"].append(
        {
            "command": shlex.join(["python", sys.argv[0], *argv]),
            "cwd": os.getcwd(),
            "python": sys.executable,
            "machine": f"{platform.platform()}, {platform.machine()}, {os.cpu_count()} CPUs",
            "date": now_iso(),
            "runs": [spec.to_dict() for spec in specs],
            "n_timesteps": args.n_timesteps,
            "eval_freq": args.eval_freq,
            "eval_episodes": args.eval_episodes,
            "jobs": args.jobs,
            "threads": args.threads,
            "extra_args": extra,
        }
    )
    grid.write_json(folder / grid.GRID_FILE, data)


def dry_run(specs: list[RunSpec], args: argparse.Namespace, extra: list[str]) -> None:
    """Print each run's command as a shell line; the runs the grid would not train (done in the logs or recorded, or
    trained with only their after-run step to run again) and the warnings are comments."""
    pending = pending_runs(specs, args, extra, say=lambda message: print(f"# {message}"))
    for spec in specs:
        folder = grid.run_dir(args.logs, args.name, spec)
        if spec in pending:
            prefix = ""
        elif grid.run_status(folder) == "failed":  # (not pending: trained, its after-run step failed)
            prefix = "# after-run step only: "
        else:
            prefix = "# skip (done): "
        command = shlex.join(train_command(spec, folder, args, extra))
        print(f"{prefix}{command} > {shlex.quote(str(folder / grid.LOG_FILE))} 2>&1")


def _raise_keyboard_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args, extra = parse_args(argv)
    specs = grid_specs(args.algos, args.envs, args.seeds)
    if args.dry_run:
        dry_run(specs, args, extra)
        return 0
    if args.n_timesteps is not None and 0 < args.n_timesteps < args.eval_freq:
        log(f"warning: --eval-freq {args.eval_freq} > --n-timesteps {args.n_timesteps}: there will be no evaluation")
    if args.backend == "ray":
        try:
            import ray_backend

            ray_backend.start(args.ray_address, cpus=args.jobs * max(args.threads, 1))
        except ImportError:
            print("run.py: error: --backend ray needs Ray: pip install 'sb3-pgx[bench]' (or ray)", file=sys.stderr)
            return 2
    record_invocation(argv, specs, args, extra)
    signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)  # `kill <runner>` stops the runs cleanly too
    return run_grid(specs, args, extra)


if __name__ == "__main__":
    sys.exit(main())
