"""Command line: ``python -m sb3_pgx train|enjoy|evaluate|plot`` (also installed as ``sb3-pgx``).

``train`` and ``enjoy`` are rl-zoo3's own ``train()``/``enjoy()``; we register our algorithms first and, when no
``--conf-file`` is given, point ``train`` at our bundled ``hyperparams/<algo>.yml`` if one exists (otherwise rl-zoo3
uses its own file, so ``--algo ppo`` behaves exactly as in the zoo). Every flag is passed through untouched. Around
them we add what a user meets in the first hour:

* a mistake on the command line (an unknown ``--env``, a misspelt ``-params`` name, an unreadable ``-params`` value, a
  bad flag) is one line on stderr and exit code 2, and leaves no empty run folder behind;
* SIGTERM (``timeout``, ``kill``, a batch scheduler) stops ``train`` as Ctrl-C does: the model trained so far is saved;
* ``train``, ``enjoy`` and ``evaluate`` run torch on one thread unless ``--num-threads`` (or ``OMP_NUM_THREADS`` /
  ``MKL_NUM_THREADS``) says otherwise (``-1``: torch's own choice): for the small networks of these algorithms one
  thread is about as fast on an idle CPU and several times faster when other work shares it;
* ``train --log-formats stdout csv`` also writes SB3's logger output (``progress.csv``, ``progress.json``, ...) into
  the run folder, for scripts that read the ``train/*`` scalars;
* ``enjoy`` on a run stopped before its final model was saved loads ``best_model.zip`` or the latest checkpoint.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager, nullcontext, suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

# Registers the path-following environments here and, since SubprocVecEnv's forkserver imports ``__main__`` (this
# module, through ``python -m sb3_pgx``) in its workers, there too.
import sb3_pgx.envs  # noqa: F401

if TYPE_CHECKING:
    from rl_zoo3.exp_manager import ExperimentManager
    from stable_baselines3.common.vec_env import VecEnv

COMMANDS = (
    ("train", "train an agent (rl-zoo3's train, with sb3-pgx's algorithms and hyperparameters)"),
    ("enjoy", "watch or replay a trained agent (rl-zoo3's enjoy)"),
    ("evaluate", "score a saved model (ours or SB3's): evaluate MODEL.zip --env ENV"),
    ("plot", "learning curves (mean ± std over seeds) from rl-zoo3 logs to PNG"),
)


def program_name() -> str:
    """``sb3-pgx`` when run as the console script, else ``python -m sb3_pgx``: the name in every usage line."""
    name = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else ""
    return "sb3-pgx" if name.removesuffix(".exe").removesuffix("-script.py") == "sb3-pgx" else "python -m sb3_pgx"


def usage(prog: str) -> str:
    width = max(len(name) for name, _ in COMMANDS)
    commands = "\n".join(f"  {name:<{width}}  {text}" for name, text in COMMANDS)
    return (
        f"usage: {prog} <command> [options]\n"
        f"       {prog} --version\n\n"
        f"commands:\n{commands}\n\n"
        f"Run `{prog} <command> --help` for the options of a command.\n"
    )


def plural(count: int, word: str) -> str:
    """``1 episode``, ``2 episodes``."""
    return f"{count} {word}" if count == 1 else f"{count} {word}s"


class CommandLineError(Exception):
    """Bad input on the command line: reported on one line, exit code 2."""


class MissingModelError(CommandLineError, ValueError):
    """No model where ``enjoy`` looks: a ``ValueError``, so that rl-zoo3's ``enjoy``, which answers a missing model in
    ``rl-trained-agents`` by downloading the sb3 organisation's agent from the Hugging Face hub, still does."""


def positive_int(text: str) -> int:
    """argparse type: an integer of at least 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {value}")
    return value


def _one_line_error(self: argparse.ArgumentParser, message: str) -> NoReturn:
    self.exit(2, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


class ArgumentParser(argparse.ArgumentParser):
    """argparse whose errors are one line, ``<prog>: error: <message> (see `<prog> --help`)``, without the usage."""

    error = _one_line_error


def _option(argv: Sequence[str], *names: str) -> str | None:
    """The value given to any of the flags ``names`` in ``argv`` (``--flag value`` or ``--flag=value``); the last one
    if given several times, as argparse reads it."""
    value = None
    for i, arg in enumerate(argv):
        if arg in names and i + 1 < len(argv):
            value = argv[i + 1]
        for name in names:
            if arg.startswith(f"{name}="):
                value = arg.split("=", 1)[1]
    return value


def _algo_from_argv(argv: Sequence[str]) -> str:
    """The value of ``--algo`` in ``argv`` (``ppo`` when absent, as in rl-zoo3)."""
    return _option(argv, "--algo") or "ppo"


def _has_conf_file(argv: Sequence[str]) -> bool:
    return any(arg in ("-conf", "--conf-file") or arg.startswith("--conf-file=") for arg in argv)


#: torch threads of ``train``, ``enjoy`` and ``evaluate`` when nothing else says (rl-zoo3's default, -1, leaves torch's
#: own choice, one thread per core). Small networks: about as fast on an idle CPU, several times faster on a busy one
#: (``benchmarks/results/threads.md``, ``threads_busy.md``).
DEFAULT_NUM_THREADS = 1
#: environment variables that set torch's thread count (read when torch starts): a user who sets them keeps them
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS")


def default_num_threads() -> int:
    """``DEFAULT_NUM_THREADS``, or -1 (torch's own choice) when a thread environment variable is set."""
    return -1 if any(os.environ.get(variable) for variable in THREAD_VARIABLES) else DEFAULT_NUM_THREADS


def with_default_num_threads(argv: Sequence[str]) -> list[str]:
    """``argv`` after ``--num-threads N`` for our default: any ``--num-threads`` of the user's (abbreviations
    included, which rl-zoo3's parsers accept) comes later and wins."""
    return ["--num-threads", str(default_num_threads()), *argv]


def asks_for_help(argv: Sequence[str]) -> bool:
    return any(arg in ("-h", "--help") for arg in argv)


@contextmanager
def help_notes(prog: str, command: str, argv: Sequence[str]) -> Iterator[None]:
    """After rl-zoo3's ``--help`` output (it exits with code 0), print what we change about its flags."""
    try:
        yield
    except SystemExit as done:
        if done.code == 0 and asks_for_help(argv):
            print_help_notes(prog, command)
        raise


#: SB3 logger output formats ``train --log-formats`` accepts (``stable_baselines3.common.logger.configure``)
LOG_FORMATS = ("stdout", "csv", "json", "log", "tensorboard")


def print_help_notes(prog: str, command: str) -> None:
    """After rl-zoo3's ``--help``: our default for ``--num-threads`` differs from the one it prints, and ``train``
    has flags of ours."""
    print(
        f"\n{prog}: --num-threads defaults to {DEFAULT_NUM_THREADS} here unless {' or '.join(THREAD_VARIABLES)} is set "
        "(one thread: about as fast for small networks on an idle CPU, much faster on a busy one); "
        "-1 leaves torch's own choice"
    )
    if command == "train":
        print(
            f"{prog}: --log-formats FORMAT [FORMAT ...] writes SB3's logger output into the run folder as well "
            f"(choose from {', '.join(LOG_FORMATS)}; e.g. `--log-formats stdout csv` adds progress.csv)"
        )
        print(
            f"{prog}: --check-finite error|warn|off: what a NaN or infinite observation or reward from the env does "
            "(default error: stop, naming the env and the step)"
        )
        print(
            f"{prog}: --heartbeat-interval SECONDS (with -optimize and --storage) makes each running trial record a "
            "heartbeat; a worker starting a trial fails those silent for twice that long (a killed worker's trial), "
            "so that no trial stays RUNNING and --max-total-trials is still reached"
        )
        print(
            f"{prog}: --bound NAME=LOW:HIGH or NAME=A,B,... (with -optimize; repeatable) draws the sampler's parameter "
            "NAME from a narrower range or a subset of its choices (e.g. `--bound batch_size_pow=5:10`)"
        )
        print(
            f"{prog}: --resume RUN_FOLDER|CHECKPOINT.zip continues a killed run from its latest checkpoint (saved with "
            "--save-freq) and what was saved beside it (VecNormalize statistics; the replay buffer with "
            "--save-replay-buffer) and trains the rest of the budget; give the run's other arguments again"
        )


def split_log_formats(argv: Sequence[str]) -> tuple[list[str], list[str]]:
    """Take ``--log-formats F [F ...]`` (ours; rl-zoo3 does not know it) out of ``argv``: (the rest, the formats of
    its last occurrence, as argparse would keep)."""
    spans = _option_spans(argv, "--log-formats")
    formats: list[str] = []
    for start, end in spans:
        formats = list(argv[start + 1 : end])
        if not formats:
            raise CommandLineError(f"--log-formats needs at least one of {', '.join(LOG_FORMATS)}")
        if unknown := [value for value in formats if value not in LOG_FORMATS]:
            raise CommandLineError(f"--log-formats: unknown format {unknown[0]!r} (choose from {', '.join(LOG_FORMATS)})")
    taken = {i for start, end in spans for i in range(start, end)}
    return [arg for i, arg in enumerate(argv) if i not in taken], formats


def is_tuning(argv: Sequence[str]) -> bool:
    """Whether ``argv`` asks rl-zoo3 for hyperparameter tuning (``-optimize``)."""
    return any(arg in ("-optimize", "--optimize-hyperparameters") for arg in argv)


def split_option_values(argv: Sequence[str], name: str, needs: str = "a value") -> tuple[list[str], list[str]]:
    """Take every ``name VALUE`` or ``name=VALUE`` (a flag of ours; rl-zoo3 does not know it) out of ``argv``: (the
    rest, the values in order). ``name`` without a value is a :class:`CommandLineError` saying it ``needs``."""
    rest: list[str] = []
    values: list[str] = []
    args = iter(argv)
    for arg in args:
        if arg == name:
            value = next(args, None)
            if value is None or value.startswith("-"):
                raise CommandLineError(f"{name} needs {needs}")
            values.append(value)
        elif arg.startswith(f"{name}="):
            values.append(arg[len(name) + 1 :])
        else:
            rest.append(arg)
    return rest, values


def split_option(argv: Sequence[str], name: str, choices: Sequence[str] = ()) -> tuple[list[str], str | None]:
    """Take a one-value flag of ours out of ``argv`` (:func:`split_option_values`): (the rest, the value of its last
    occurrence or None). With ``choices``, any other value is a :class:`CommandLineError`."""
    rest, values = split_option_values(argv, name)
    value = values[-1] if values else None
    if choices and value is not None and value not in choices:
        raise CommandLineError(f"{name}: {value!r} is not one of {', '.join(choices)}")
    return rest, value


def split_heartbeat_interval(argv: Sequence[str]) -> tuple[list[str], int | None]:
    """Take ``--heartbeat-interval SECONDS`` (ours) out of ``argv``; it needs ``-optimize`` and ``--storage``."""
    rest, value = split_option(argv, "--heartbeat-interval")
    if value is None:
        return rest, None
    try:
        seconds = positive_int(value)
    except argparse.ArgumentTypeError as error:
        raise CommandLineError(f"--heartbeat-interval: {error}") from None
    if not is_tuning(rest) or _option(rest, "--storage") is None:
        raise CommandLineError("--heartbeat-interval is for tuning: it needs -optimize and --storage")
    return rest, seconds


def split_bounds(argv: Sequence[str]) -> tuple[list[str], dict[str, Any]]:
    """Take every ``--bound NAME=LOW:HIGH`` or ``--bound NAME=A,B,...`` (ours; with ``-optimize``) out of ``argv``:
    (the rest, name -> :class:`~sb3_pgx.samplers.SearchBound`)."""
    from sb3_pgx.samplers import SearchBound

    needs = "NAME=LOW:HIGH or NAME=A,B,... (a parameter of the sampler)"
    rest, values = split_option_values(argv, "--bound", needs)
    bounds: dict[str, Any] = {}
    for value in values:
        name, equals, text = value.partition("=")
        if not name or not equals:
            raise CommandLineError(f"--bound needs {needs}")
        if name in bounds:
            raise CommandLineError(f"--bound {name} is given twice")
        try:
            bounds[name] = SearchBound.parse(text)
        except ValueError as error:
            raise CommandLineError(f"--bound {name}: {error}") from None
    if bounds and not is_tuning(rest):
        raise CommandLineError("--bound is for tuning: it needs -optimize")
    return rest, bounds


def with_default_conf_file(argv: Sequence[str]) -> list[str]:
    """Append ``--conf-file`` pointing at our bundled YAML for ``--algo`` unless the user gave one.

    For an algorithm that rl-zoo3 also ships a file for (e.g. ``ppo``, ``ddpg``), ours is used only when it has an
    entry for ``--env`` (or a ``default``); every other env keeps the zoo's own settings.
    """
    import yaml

    from sb3_pgx.zoo import ZOO_ALGOS, bundled_hyperparams

    args = list(argv)
    if _has_conf_file(args):
        return args
    algo = _algo_from_argv(args)
    conf = bundled_hyperparams(algo)
    if conf is None:
        return args
    if algo not in ZOO_ALGOS:
        entries = yaml.safe_load(conf.read_text()) or {}
        if _option(args, "--env") not in entries and "default" not in entries:
            return args
    return [*args, "--conf-file", str(conf)]


def patch_zoo_trial_loading_and_eval_env_kwargs() -> None:
    """Two fixes to rl-zoo3 2.9's ``ExperimentManager``, applied once before ``train``.

    * ``--trial-id``: the zoo tests ``if self.trial_id:`` before reading a stored trial, so trial 0 (often the best
      one of a short study) silently trains the YAML defaults instead; and a trial's ``policy_kwargs`` replace the
      entry's, dropping e.g. its features extractor. We apply every trial in the zoo's order (YAML, then the trial,
      then ``-params``), its ``policy_kwargs`` over the entry's (``refine_policy_kwargs``), as the trials trained.
    * ``env_kwargs`` in a YAML entry reach the training envs but not the evaluation env (the zoo copies them only
      from ``--env-kwargs``), so an entry that changes the observation space crashes at the first evaluation. Unless
      ``--eval-env-kwargs`` is given, the evaluation env now gets the training env's keywords, as the zoo's own
      comment intends.
    """
    from collections import OrderedDict

    from rl_zoo3.exp_manager import ExperimentManager

    from sb3_pgx.samplers import refine_policy_kwargs
    from sb3_pgx.zoo import zoo_policy_kwargs

    if getattr(ExperimentManager, "_sb3_pgx_patched", False):
        return
    read_hyperparameters = ExperimentManager.read_hyperparameters
    preprocess_hyperparameters = ExperimentManager._preprocess_hyperparams

    def read_with_trial(self: ExperimentManager) -> tuple[dict, dict]:
        trial_id, self.trial_id = self.trial_id, None  # the zoo's own loading would skip trial 0
        try:
            hyperparams, saved = read_hyperparameters(self)
        finally:
            self.trial_id = trial_id
        if trial_id is not None and self.storage and self.study_name:
            print(f"Loading trial {trial_id} from Optuna study...")
            trial = self.load_trial(self.storage, self.study_name, trial_id)
            # the entry with -params applied is the base the trial trained on, its policy_kwargs included
            hyperparams.update(refine_policy_kwargs(zoo_policy_kwargs(hyperparams.get("policy_kwargs")), trial))
            hyperparams.update({k: v for k, v in (self.custom_hyperparams or {}).items() if k != "policy_kwargs"})
            saved = OrderedDict((key, hyperparams[key]) for key in sorted(hyperparams))
        return hyperparams, saved

    def preprocess_with_eval_env_kwargs(self: ExperimentManager, hyperparams: dict) -> tuple:
        result = preprocess_hyperparameters(self, hyperparams)
        if self._eval_env_kwargs_args is None:
            self.eval_env_kwargs = self.env_kwargs
        return result

    ExperimentManager.read_hyperparameters = read_with_trial  # type: ignore[method-assign]
    ExperimentManager._preprocess_hyperparams = preprocess_with_eval_env_kwargs  # type: ignore[method-assign]
    ExperimentManager._sb3_pgx_patched = True  # type: ignore[attr-defined]


#: the name of ``patch_zoo_trial_loading_and_eval_env_kwargs`` in sb3-pgx 0.2 (deprecated)
patch_zoo_trial_zero_and_eval_env_kwargs = patch_zoo_trial_loading_and_eval_env_kwargs


def create_shared_study(argv: Sequence[str], attempts: int = 6) -> None:
    """Create the study of a database-backed ``-optimize`` run before rl-zoo3 opens it.

    Several workers started at once on an empty database race to create Optuna's schema, and all but one crash
    (optuna/optuna#1092; Optuna's advice is to create the study first). Creating it here, retrying while another
    worker holds the schema half-made, lets any number of workers start together. Journal files need none of this.
    """
    storage, study_name = _option(argv, "--storage"), _option(argv, "--study-name")
    if not is_tuning(argv) or storage is None or study_name is None or storage.endswith(".log"):
        return
    import random
    import time

    import optuna
    from sqlalchemy.exc import SQLAlchemyError

    for attempt in range(attempts):
        try:
            optuna.create_study(storage=storage, study_name=study_name, direction="maximize", load_if_exists=True)
            return
        except SQLAlchemyError:
            if attempt == attempts - 1:
                raise
            time.sleep(0.2 + random.random())


def require_zoo() -> None:
    """Exit with a one-line message (code 2) when the ``zoo`` extra, which the command line runs on, is missing."""
    try:
        import rl_zoo3  # noqa: F401
    except ImportError:
        message = 'sb3_pgx: the command line needs rl-zoo3: install the zoo extra (pip install -e ".[zoo]" in a checkout)'
        print(message, file=sys.stderr)
        sys.exit(2)


def _option_spans(argv: Sequence[str], name: str) -> list[tuple[int, int]]:
    """Where an ``nargs="+"`` flag occurs in ``argv``: (index of ``name``, index after its values) for each time."""
    spans = []
    for start, arg in enumerate(argv):
        if arg == name:
            end = start + 1
            while end < len(argv) and not argv[end].startswith("-"):
                end += 1
            spans.append((start, end))
    return spans


def _option_values(argv: Sequence[str], name: str) -> list[str]:
    """The values of an ``nargs="+"`` flag in ``argv``: the arguments after ``name`` up to the next flag."""
    return [value for start, end in _option_spans(argv, name) for value in argv[start + 1 : end]]


def check_train_arguments(argv: Sequence[str]) -> None:
    """Raise :class:`CommandLineError` if ``--env`` (CartPole-v1 when absent, as in rl-zoo3) is not registered, or
    ``-i/--trained-agent`` is not a model zip.

    The tests rl-zoo3's ``train`` makes (the env after importing ``--gym-packages`` and the envs the zoo registers),
    made before it so that the answer is one line instead of a traceback.
    """
    import difflib
    import importlib

    import gymnasium as gym
    import rl_zoo3.import_envs  # noqa: F401 (registers the envs of installed optional packages, as train does)

    if asks_for_help(argv):
        return
    agent = _option(argv, "-i", "--trained-agent")
    if agent and not (agent.endswith(".zip") and os.path.isfile(agent)):
        raise CommandLineError(f"--trained-agent {agent!r} is not a model .zip file")

    for module in _option_values(argv, "--gym-packages"):
        try:
            importlib.import_module(module)
        except ImportError as error:
            raise CommandLineError(f"cannot import --gym-packages module {module!r}: {error}") from None
    env_id = _option(argv, "--env") or "CartPole-v1"
    registered = list(gym.envs.registry)
    if env_id in registered:
        return
    same_but_case = [name for name in registered if name.lower() == env_id.lower()]
    matches = same_but_case or difflib.get_close_matches(env_id, registered, n=1)
    hint = f"did you mean {matches[0]!r}?" if matches else "an env of another package needs --gym-packages PACKAGE"
    if env_id.startswith("MinAtar/") and not any(name.startswith("MinAtar/") for name in registered):
        hint = 'the MinAtar games need the minatar extra (pip install -e ".[minatar]" in a checkout)'
    raise CommandLineError(f"unknown env {env_id!r} (not in gymnasium's registry); {hint}")


#: constructor arguments that rl-zoo3 passes itself, from its own flags
_SET_BY_THE_ZOO = {
    "env": "--env",
    "seed": "--seed",
    "verbose": "--verbose",
    "device": "--device",
    "tensorboard_log": "--tensorboard-log",
}

#: keys rl-zoo3 still takes out after ``_preprocess_hyperparams`` (turned into ``action_noise`` for DDPG/TD3/SAC)
_TAKEN_LATER_BY_THE_ZOO = frozenset({"noise_type", "noise_std"})


def check_hyperparameter_names(algo: str, hyperparams: dict[str, Any], custom: dict[str, Any] | None, config: str) -> None:
    """Raise :class:`CommandLineError` for a hyperparameter the algorithm's constructor does not take.

    ``hyperparams`` is what rl-zoo3 passes to the constructor (YAML entry and ``-params``, after the zoo has taken out
    its own keys such as ``n_timesteps`` or ``normalize``). Names are checked against the constructor signatures along
    the class's MRO, as far as classes forward ``**kwargs`` (sb3-pgx's K-fold mixin does).
    """
    import difflib

    from rl_zoo3 import ALGOS

    from sb3_pgx.common.typecheck import as_hinted, constructor_arguments, constructor_types, describe, matches

    algo_class = ALGOS[algo]
    accepted, complete = constructor_arguments(algo_class)
    types = constructor_types(algo_class)
    problems = []
    for key, value in hyperparams.items():
        if key in _TAKEN_LATER_BY_THE_ZOO:
            continue
        where = "in -params" if custom and key in custom else f"in {config}"
        if key in _SET_BY_THE_ZOO:
            problems.append(f"{key!r} ({where}) is set from the command line: use {_SET_BY_THE_ZOO[key]}")
        elif complete and key not in accepted:
            valid = sorted(name for name in accepted - set(_SET_BY_THE_ZOO) if not name.startswith("_"))
            match = difflib.get_close_matches(key, valid, n=1)
            hint = f"did you mean {match[0]!r}?" if match else f"{algo_class.__name__} takes: {', '.join(valid)}"
            problems.append(f"unknown hyperparameter {key!r} for {algo} ({where}); {hint}")
        elif key in types and not matches(value, types[key]):
            problems.append(f"hyperparameter {key!r} ({where}) must be {describe(types[key])}, got {value!r}")
        elif key in types:
            hyperparams[key] = as_hinted(value, types[key])
    if problems:
        raise CommandLineError("; ".join(problems))


def check_zoo_keys(hyperparams: dict[str, Any], custom: dict[str, Any] | None, config: str) -> None:
    """Raise :class:`CommandLineError` for an ``n_timesteps`` or ``n_envs`` that is not a count (rl-zoo3 would fail
    with a message that does not name the key), and turn an integral float such as ``1e6`` into an int."""
    from sb3_pgx.common.typecheck import as_hinted, matches

    for key, minimum in (("n_timesteps", 0), ("n_envs", 1)):
        value = hyperparams.get(key)
        if value is None:
            continue
        if not matches(value, int) or value < minimum:
            where = "in -params" if custom and key in custom else f"in {config}"
            raise CommandLineError(f"{key!r} ({where}) must be a whole number >= {minimum}, got {value!r}")
        hyperparams[key] = as_hinted(value, int)


@dataclass
class TrainingRun:
    """What ``train`` has done so far, for the SIGTERM handler and for cleaning up after a run that never started."""

    created_folder: str | None = None  # run folder created by this process
    created_parents: list[str] = field(default_factory=list)  # and the folders above it it created, deepest first
    learning: bool = False  # model.learn has been called
    finishing: bool = False  # learning is over: saving the model
    stop_signal: int | None = None  # first SIGTERM received
    log_formats: list[str] = field(default_factory=list)  # --log-formats: SB3 logger outputs in the run folder
    check_finite: str = "error"  # --check-finite: what a NaN or infinite observation or reward does
    resume_from: str | None = None  # --resume: the checkpoint training continues from
    optimizing: bool = False  # -optimize: trials, not one training run
    bounds: dict[str, Any] = field(default_factory=dict)  # --bound: narrower sampler ranges, name -> SearchBound

    def resumed(self, kind: str) -> str | None:
        """The file of ``kind`` (``"vecnormalize"``, ``"replay_buffer"``) saved beside the checkpoint the run resumes
        from, if any."""
        return None if self.resume_from is None else checkpoint_companions(Path(self.resume_from))[kind]


def _only_empty_logs(folder: Path) -> bool:
    """True if ``folder`` holds nothing but monitor headers and the zoo's config files (nothing a user would keep)."""
    for path in folder.rglob("*"):
        if path.is_dir():
            continue
        if path.name.endswith(".monitor.csv"):
            with path.open() as file:
                if sum(1 for _ in file) > 2:  # a JSON comment, the header, then one row per episode
                    return False
        elif path.name not in ("config.yml", "args.yml", "command.txt"):
            return False
    return True


def remove_unstarted_run(run: TrainingRun) -> None:
    """Remove the run folder of a run that stopped before training started, so ``enjoy`` does not pick it as latest."""
    import shutil

    folder = Path(run.created_folder) if run.created_folder else None
    if folder is not None and not run.learning and folder.is_dir() and _only_empty_logs(folder):
        shutil.rmtree(folder, ignore_errors=True)
        for parent in run.created_parents:  # e.g. logs/ and logs/ppg/ of a first run
            with suppress(OSError):  # not empty: another run is there
                os.rmdir(parent)


def claim_run_folder(save_path: str, env_name: Any) -> str:
    """Create the run folder rl-zoo3 chose (``<env>_<N>``), or the next free one if another run took it first.

    rl-zoo3 picks N as one more than the highest in the folder when it starts, but creates the folder only after it
    has read the hyperparameters: two runs started together pick the same N and write into one folder. ``mkdir``
    either creates a folder or fails, so each run gets its own."""
    from rl_zoo3.utils import get_latest_run_id

    path = Path(save_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    numbered = path.name.rsplit("_", 1)[-1].isdigit()  # not with --uuid, whose names do not collide
    while True:
        try:
            path.mkdir()
            return str(path)
        except FileExistsError:
            if not numbered:
                raise CommandLineError(f"run folder {path} exists already; nothing is written into it") from None
            path = path.with_name(f"{env_name}_{get_latest_run_id(str(path.parent), env_name) + 1}")


@contextmanager
def keeping_step_count(algo_class: type) -> Iterator[None]:
    """While in the block, ``algo_class.learn`` continues ``num_timesteps`` (``reset_num_timesteps=False``), for
    rl-zoo3's ``learn``, which calls it without. (On the class: an attribute on the model would be saved with it.)"""
    had_own = "learn" in vars(algo_class)
    learn = algo_class.learn  # type: ignore[attr-defined]

    def learn_on(self: Any, total_timesteps: int, *args: Any, **kwargs: Any) -> Any:
        return learn(self, total_timesteps, *args, **{**kwargs, "reset_num_timesteps": False})

    algo_class.learn = learn_on  # type: ignore[attr-defined]
    try:
        yield
    finally:
        if had_own:
            algo_class.learn = learn  # type: ignore[attr-defined]
        else:
            del algo_class.learn  # type: ignore[attr-defined]


def experiment_manager_class(run: TrainingRun) -> type[ExperimentManager]:
    """rl-zoo3's ExperimentManager, checking hyperparameter names and recording the progress of ``run``."""
    from rl_zoo3.exp_manager import ExperimentManager

    class Manager(ExperimentManager):
        def setup_experiment(self) -> Any:
            # rl-zoo3 and SB3 check the hyperparameters with ValueError/AssertionError ("Hyperparameters not found for
            # ppg-MountainCar-v0", "`batch_size` must be greater than 1"): bad input, reported on one line (with the
            # traceback at --verbose 2)
            try:
                return super().setup_experiment()
            except (ValueError, TypeError, AssertionError) as error:
                if isinstance(error, CommandLineError) or not str(error) or self.verbose >= 2:
                    raise
                raise CommandLineError(f"cannot set up {self.algo} on {self.env_name.gym_id}: {error}") from error

        def _preprocess_hyperparams(self, hyperparams: dict[str, Any]) -> tuple:
            if "n_timesteps" not in hyperparams:  # rl-zoo3 needs the key even when -n gives the budget
                if self.n_timesteps <= 0:
                    raise CommandLineError(
                        f"the entry for {self.env_name.gym_id} in {self.config} has no n_timesteps: add it, or give -n"
                    )
                hyperparams["n_timesteps"] = self.n_timesteps
            check_zoo_keys(hyperparams, self.custom_hyperparams, self.config)
            result = super()._preprocess_hyperparams(hyperparams)
            check_hyperparameter_names(self.algo, result[0], self.custom_hyperparams, self.config)
            return result

        def hyperparameters_optimization(self) -> None:
            # a trial's sampled policy_kwargs refine the entry's (which keeps e.g. its features extractor) instead of
            # replacing them, as when the trial is trained again with --trial-id. (The registry is swapped for the
            # whole optimisation: --n-jobs threads share this manager, so they share the swap.)
            from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER
            from stable_baselines3 import HerReplayBuffer

            from sb3_pgx.samplers import (
                SearchBoundError,
                bounded_sampler,
                check_bounds,
                offline_additional_args,
                refine_policy_kwargs,
            )

            sample = HYPERPARAMS_SAMPLER[self.algo]
            bounded = bounded_sampler(sample, run.bounds)
            entry = self._hyperparams.get("policy_kwargs")

            def refined_sample(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
                return refine_policy_kwargs(entry, bounded(trial, n_actions, n_envs, additional_args))

            HYPERPARAMS_SAMPLER[self.algo] = refined_sample
            try:
                if run.bounds:  # a bound that does not fit the sampler stops here, before the first trial
                    her = self._hyperparams.get("replay_buffer_class") == HerReplayBuffer
                    n_envs = 1 if self.algo == "ars" else self.n_envs  # (as the zoo's objective)
                    check_bounds(sample, run.bounds, self.n_actions, n_envs, offline_additional_args(her))
                super().hyperparameters_optimization()
            except SearchBoundError as error:  # (also from a trial: a range that depends on another draw, left empty)
                raise CommandLineError(str(error)) from None
            finally:
                HYPERPARAMS_SAMPLER[self.algo] = sample

        def _preprocess_action_noise(
            self, hyperparams: dict[str, Any], saved_hyperparams: dict[str, Any], env: VecEnv
        ) -> dict[str, Any]:
            result = super()._preprocess_action_noise(hyperparams, saved_hyperparams, env)
            # the zoo tells the Optuna samplers the action dimension of a Box space only (for DDPG's noise; it keeps
            # that); NPG's KL range grows with the number of KL terms, the action dimension of the other spaces too
            from gymnasium import spaces
            from stable_baselines3.common.preprocessing import get_action_dim

            if not isinstance(env.action_space, spaces.Box):
                self.n_actions = get_action_dim(env.action_space)
            return result

        def _maybe_normalize(self, env: VecEnv, eval_env: bool) -> VecEnv:
            from stable_baselines3.common.vec_env import VecNormalize

            from sb3_pgx.common.finite import CheckFinite

            # below VecNormalize: an infinite reward would otherwise spoil its running variance first
            env = CheckFinite(env, repr(self.env_name.gym_id), run.check_finite)
            statistics = run.resumed("vecnormalize")
            if statistics is None:
                if run.resume_from is not None and self.normalize and not eval_env:
                    print(
                        f"warning: no VecNormalize statistics saved with {run.resume_from}; the run's final ones "
                        "if there are any, else fresh ones",
                        file=sys.stderr,
                    )
                return super()._maybe_normalize(env, eval_env)
            # the statistics of the checkpoint (rl-zoo3 would look for the final ones of the run, if any)
            normalized = VecNormalize.load(statistics, env)
            if eval_env:
                normalized.training = normalized.norm_reward = False
            return normalized

        def create_callbacks(self) -> None:
            from stable_baselines3.common.callbacks import CheckpointCallback

            super().create_callbacks()
            for callback in self.callbacks:  # each checkpoint gets its VecNormalize statistics, to resume from
                if isinstance(callback, CheckpointCallback):
                    callback.save_vecnormalize = True
                    # and, with --save-replay-buffer, an off-policy model's replay buffer (rl-zoo3 saves the final one)
                    callback.save_replay_buffer = callback.save_replay_buffer or self.save_replay_buffer

        def _load_pretrained_agent(self, hyperparams: dict[str, Any], env: VecEnv) -> Any:
            if run.resume_from is None:
                return super()._load_pretrained_agent(hyperparams, env)
            # --resume: the checkpoint with the replay buffer saved beside it, not the run's final buffer, which
            # rl-zoo3 loads with -i when the folder has one (it holds transitions from after the checkpoint)
            from rl_zoo3.utils import ALGOS
            from stable_baselines3 import HerReplayBuffer
            from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

            for fixed in ("policy", "policy_kwargs"):  # (the checkpoint's own, as rl-zoo3 does for -i)
                hyperparams.pop(fixed, None)
            print(f"Loading the checkpoint {run.resume_from}")
            model = ALGOS[self.algo].load(
                run.resume_from,
                env=env,
                seed=self.seed,
                tensorboard_log=self.tensorboard_log,
                verbose=self.verbose,
                device=self.device,
                **hyperparams,
            )
            if not isinstance(model, OffPolicyAlgorithm):
                return model
            if (buffer := run.resumed("replay_buffer")) is not None:
                made_for_run = model.replay_buffer  # (SB3's load builds an empty one with the run's settings)
                model.load_replay_buffer(buffer, truncate_last_traj=False)
                check_resumed_replay_buffer(model.replay_buffer, made_for_run, buffer)
                if isinstance(model.replay_buffer, HerReplayBuffer):
                    # the resumed run starts new episodes: a HER buffer's unfinished last episode is cut off
                    model.replay_buffer.truncate_last_trajectory()
                print(f"Loaded the checkpoint's replay buffer: {model.replay_buffer.size()} transitions")  # type: ignore[union-attr]
            else:
                hint = "" if self.save_replay_buffer else " (train with --save-replay-buffer to save one with each checkpoint)"
                print(
                    f"warning: no replay buffer saved with {run.resume_from}{hint}; the run resumes with an empty one",
                    file=sys.stderr,
                )
            return model

        def create_log_folder(self) -> None:
            parent = Path(self.save_path).parent
            while not parent.exists():
                run.created_parents.append(str(parent))
                parent = parent.parent
            if not self.optimize_hyperparameters:
                self.save_path = claim_run_folder(self.save_path, self.env_name)
                self.params_path = f"{self.save_path}/{self.env_name}"
                run.created_folder = self.save_path
            elif not os.path.exists(self.save_path):
                run.created_folder = self.save_path
            super().create_log_folder()

        def learn(self, model: Any) -> None:
            if run.resume_from is not None:  # continue the step count up to the run's budget
                remaining = self.n_timesteps - model.num_timesteps
                if remaining <= 0:
                    raise CommandLineError(
                        f"--resume: {run.resume_from} has trained {model.num_timesteps} steps already, the whole budget "
                        f"of {self.n_timesteps} (-n sets a larger one)"
                    )
                print(f"Resuming at {model.num_timesteps} steps: {remaining} to go")
                self.n_timesteps = remaining
            if run.log_formats:  # SB3 keeps a logger set before learn() instead of making its stdout-only default
                from stable_baselines3.common.logger import configure

                model.set_logger(configure(self.save_path, run.log_formats))
            run.learning = True
            # the zoo's learn returns on KeyboardInterrupt (Ctrl-C, or SIGTERM below), so that the model is saved; one
            # that arrives while it closes the envs after training is suppressed here, for the same reason
            continuing = keeping_step_count(type(model)) if run.resume_from is not None else nullcontext()
            with suppress(KeyboardInterrupt), continuing:
                super().learn(model)
            run.finishing = True

    return Manager


@contextmanager
def sigterm_stops_training(run: TrainingRun, prog: str) -> Iterator[None]:
    """While in the block, SIGTERM raises KeyboardInterrupt in the main thread, which rl-zoo3 handles as Ctrl-C.

    During ``learn`` that ends training and the model is saved; before, the run stops. Further SIGTERMs, and any
    SIGTERM once training is over, are ignored with a notice, so that saving the model is not cut short.
    """
    if threading.current_thread() is not threading.main_thread() or run.optimizing:
        # (-optimize: Optuna runs the trials, possibly in threads, and handles its own interruption)
        yield
        return

    def stop(signum: int, frame: Any) -> None:
        if run.stop_signal is not None or run.finishing:
            print(f"{prog}: SIGTERM: already stopping, saving the model first (SIGKILL stops at once)", file=sys.stderr)
            return
        run.stop_signal = signum
        then = "stopping training and saving the model, as on Ctrl-C" if run.learning else "stopping before training"
        print(f"{prog}: SIGTERM: {then}", file=sys.stderr, flush=True)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextmanager
def one_line_zoo_errors() -> Iterator[None]:
    """rl-zoo3's own parsers report errors on one line too, and so does an unreadable ``-params NAME:VALUE``."""
    from rl_zoo3.utils import StoreDict

    store = StoreDict.__call__

    def store_or_fail(self: StoreDict, parser: argparse.ArgumentParser, namespace: Any, values: Any, option: Any = None):
        try:
            store(self, parser, namespace, values, option)
        except Exception as error:  # eval() of the user's text: any exception is a bad value
            bad = next((value for value in values if not _evaluates(value)), values)
            parser.error(f"argument {option}: cannot read {bad!r} as NAME:VALUE with a Python VALUE ({error})")

    error = argparse.ArgumentParser.error
    argparse.ArgumentParser.error = _one_line_error  # type: ignore[method-assign,assignment]
    StoreDict.__call__ = store_or_fail  # type: ignore[method-assign]
    try:
        yield
    finally:
        argparse.ArgumentParser.error = error  # type: ignore[method-assign]
        StoreDict.__call__ = store  # type: ignore[method-assign]


def _evaluates(argument: str) -> bool:
    try:
        eval(":".join(argument.split(":")[1:]))  # as rl-zoo3's StoreDict reads it
    except Exception:
        return False
    return True


def _checkpoint_steps(path: Path) -> int:
    return int(path.name.split("_")[-2])


def _available_models(log_path: Path, env_name: str) -> str:
    """What ``enjoy`` could load from ``log_path``, with the flag that loads it."""
    found = []
    if (log_path / f"{env_name}.zip").is_file():
        found.append(f"the final model {env_name}.zip (no flag)")
    if (log_path / "best_model.zip").is_file():
        found.append("best_model.zip (--load-best)")
    steps = sorted(_checkpoint_steps(path) for path in log_path.glob("rl_model_*_steps.zip"))
    if steps:
        found.append(f"checkpoints at {', '.join(map(str, steps))} steps (--load-checkpoint N, --load-last-checkpoint)")
    return "; ".join(found) if found else "nothing"


def _runs_with_a_model(folder: str, algo: str, env_name: str) -> list[int]:
    runs = []
    for path in Path(folder, algo).glob(f"{env_name}_*"):
        run_id = path.name[len(env_name) + 1 :]
        if run_id.isdigit() and path.is_dir() and any(path.glob("*.zip")):
            runs.append(int(run_id))
    return sorted(runs)


def model_path_with_fallback(
    get_model_path: Callable[..., tuple[str, str, str]],
    prog: str,
    exp_id: int,
    folder: str,
    algo: str,
    env_name: Any,
    load_best: bool = False,
    load_checkpoint: Any = None,
    load_last_checkpoint: bool = False,
) -> tuple[str, str, str]:
    """rl-zoo3's ``get_model_path`` for ``enjoy``, with a fallback and one-line errors.

    Without ``--load-best``/``--load-checkpoint``/``--load-last-checkpoint``, a run stopped before its final model was
    saved (SIGKILL, a crash, a machine going down) still has ``best_model.zip`` or checkpoints: the best model, else the
    latest checkpoint, is loaded with a notice on stderr. A missing run or model is a :class:`CommandLineError`.
    """
    from rl_zoo3.utils import get_latest_run_id

    from sb3_pgx.zoo import ZOO_ALGOS

    # the hub has no agents of sb3-pgx's algorithms: for those, no download attempt (and its traceback)
    error_class: type[CommandLineError] = CommandLineError if algo in ZOO_ALGOS else MissingModelError
    if exp_id == 0:
        exp_id = get_latest_run_id(os.path.join(folder, algo), env_name)
        print(f"Loading latest experiment, id={exp_id}")
        exp_id = exp_id or -1  # no numbered run: the zoo looks in <folder>/<algo> itself
    log_path = Path(folder, algo, f"{env_name}_{exp_id}") if exp_id > 0 else Path(folder, algo)
    if not log_path.is_dir():
        runs = _runs_with_a_model(folder, algo, env_name)
        if runs:
            others = f"runs with a model: --exp-id {', '.join(map(str, runs))}"
        elif Path(folder) != Path("logs") and (trained := _runs_with_a_model("logs", algo, env_name)):
            # enjoy's default folder is rl-trained-agents, train's is logs
            others = (
                f"but logs, train's default folder, has {plural(len(trained), 'run')} of {algo} on {env_name}: add -f logs"
            )
        else:
            others = f"no {algo} run on {env_name} there"
        raise error_class(f"no run folder {log_path} ({others}; -f/--folder sets the log folder)")
    try:
        return get_model_path(exp_id, folder, algo, env_name, load_best, load_checkpoint, load_last_checkpoint)
    except (AssertionError, ValueError):
        pass
    available = _available_models(log_path, env_name)
    if load_best:
        raise error_class(f"no best model {log_path / 'best_model.zip'} (train with --eval-freq); found: {available}")
    if load_checkpoint is not None:
        missing = log_path / f"rl_model_{load_checkpoint}_steps.zip"
        raise error_class(f"no checkpoint {missing} (train with --save-freq); found: {available}")
    if load_last_checkpoint:
        raise error_class(f"no checkpoint rl_model_<N>_steps.zip in {log_path} (train with --save-freq); found: {available}")
    fallbacks = [
        log_path / "best_model.zip",
        *sorted(log_path.glob("rl_model_*_steps.zip"), key=_checkpoint_steps, reverse=True),
    ]
    model = next((path for path in fallbacks if path.is_file()), None)
    final = log_path / f"{env_name}.zip"
    if model is None:
        runs = [run for run in _runs_with_a_model(folder, algo, env_name) if run != exp_id]
        others = f"; runs with a model: --exp-id {', '.join(map(str, runs))}" if runs else ""
        raise error_class(
            f"no model in {log_path}: no final model {final.name}, no best_model.zip (--load-best) and no checkpoint "
            f"rl_model_<N>_steps.zip (--load-checkpoint N): the run stopped before saving one{others}"
        )
    print(f"{prog}: no final model {final} (training was stopped?): loading {model} instead", file=sys.stderr)
    kind = "best-model" if model.name == "best_model.zip" else f"checkpoint-{_checkpoint_steps(model)}"
    return f"{kind}-{algo}-{env_name}", str(model), str(log_path)


#: what a checkpoint may have beside it: ``rl_model_<kind>_<N>_steps.pkl``
CHECKPOINT_COMPANIONS = ("vecnormalize", "replay_buffer")


def checkpoint_companions(checkpoint: Path) -> dict[str, str | None]:
    """The files saved beside a checkpoint ``rl_model_<N>_steps.zip``: its VecNormalize statistics and its replay
    buffer (kind -> path, ``None`` where there is none)."""
    found: dict[str, str | None] = dict.fromkeys(CHECKPOINT_COMPANIONS)
    if re.fullmatch(r"rl_model_\d+_steps\.zip", checkpoint.name):
        for kind in CHECKPOINT_COMPANIONS:
            candidate = checkpoint.with_name(f"rl_model_{kind}_{_checkpoint_steps(checkpoint)}_steps.pkl")
            found[kind] = str(candidate) if candidate.is_file() else None
    return found


#: what a replay buffer keeps for itself besides its shape, where its class has it (its storage; SB3's n-step buffer
#: its discount and the number of steps it sums rewards over, HER's buffer its goal relabelling)
BUFFER_SETTINGS = (
    "optimize_memory_usage",
    "handle_timeout_termination",
    "n_steps",
    "gamma",
    "n_sampled_goal",
    "goal_selection_strategy",
    "copy_info_dict",
)


def check_resumed_replay_buffer(loaded: Any, made_for_run: Any, path: str) -> None:
    """Refuse a checkpoint's replay buffer (``loaded``) that does not fit the resumed run, whose own empty buffer is
    ``made_for_run``: one filled by another number of envs cannot take this run's transitions, and one of another
    class, size, storage, discount or goal relabelling would silently keep its own instead of the run's (SB3's
    ``load_replay_buffer`` puts the saved buffer in place as it is)."""

    def settings(buffer: Any) -> dict[str, Any]:
        # (SB3 keeps buffer_size // n_envs transitions per env)
        found = {
            "replay_buffer_class": type(buffer).__name__,
            "n_envs": buffer.n_envs,
            "buffer_size per env": buffer.buffer_size,
        }
        return found | {name: getattr(buffer, name) for name in BUFFER_SETTINGS if hasattr(buffer, name)}

    saved, wanted = settings(loaded), settings(made_for_run)
    names = [*saved, *(name for name in wanted if name not in saved)]
    differ = [
        f"{name} {saved.get(name)} (this run: {wanted.get(name)})" for name in names if saved.get(name) != wanted.get(name)
    ]
    if differ:
        raise CommandLineError(
            f"the replay buffer {path} was made with {', '.join(differ)}: resume with the checkpoint's settings"
        )
    # each env's last transition keeps its next observation in the slot the resumed run writes first; one that
    # ended an episode does not use it
    if saved["optimize_memory_usage"] and loaded.size() > 0:
        last = (loaded.pos - 1) % loaded.buffer_size
        if n_open := int((loaded.dones[last] == 0).sum()):
            print(
                "warning: with optimize_memory_usage=True the buffer keeps each next observation as the following "
                "transition's observation, so the resumed run's first observations replace the next observation of "
                f"the checkpoint's last transition in {n_open} env(s)",
                file=sys.stderr,
            )


def resume_point(resume: str, argv: Sequence[str]) -> str:
    """The checkpoint ``--resume`` continues from: a checkpoint zip, or the latest complete ``rl_model_<N>_steps.zip``
    of a run folder (its :func:`checkpoint_companions` are what it resumes with). In a folder, a checkpoint without a
    file that an earlier checkpoint has beside it (a run killed while saving them) is passed over for the latest one
    that has them all."""
    if _option(argv, "-i", "--trained-agent"):
        raise CommandLineError("give --resume or -i/--trained-agent, not both")
    if is_tuning(argv):
        raise CommandLineError("--resume continues a training run; it does not go with -optimize")
    path = Path(resume)
    if path.is_dir():
        checkpoints = sorted(path.glob("rl_model_*_steps.zip"), key=_checkpoint_steps)
        if not checkpoints:
            raise CommandLineError(f"--resume: no checkpoint rl_model_<N>_steps.zip in {path} (train with --save-freq)")
        beside = {checkpoint: {k for k, f in checkpoint_companions(checkpoint).items() if f} for checkpoint in checkpoints}
        saved = set().union(*beside.values())
        path = next((checkpoint for checkpoint in reversed(checkpoints) if beside[checkpoint] >= saved), checkpoints[-1])
        if path != checkpoints[-1]:
            print(
                f"--resume: {checkpoints[-1].name} lacks files its run saved beside earlier checkpoints (killed while "
                f"saving them?): resuming from {path.name}",
                file=sys.stderr,
            )
    elif not (path.is_file() and path.suffix == ".zip"):
        raise CommandLineError(f"--resume {resume!r} is neither a run folder nor a model .zip file")
    return str(path)


def train(argv: Sequence[str], prog: str) -> None:
    """rl-zoo3's ``train`` with our checks, stopping on SIGTERM, and no run folder left by a run that never started."""
    import rl_zoo3.train

    argv, log_formats = split_log_formats(argv)
    argv, heartbeat_interval = split_heartbeat_interval(argv)
    argv, bounds = split_bounds(argv)
    from sb3_pgx.common.finite import CHECK_FINITE_MODES

    argv, check_finite = split_option(argv, "--check-finite", CHECK_FINITE_MODES)
    argv, resume = split_option(argv, "--resume")
    resume_from = None if resume is None else resume_point(resume, argv)
    if resume_from is not None:
        argv = [*argv, "-i", resume_from]
    check_train_arguments(argv)
    patch_zoo_trial_loading_and_eval_env_kwargs()
    create_shared_study(argv)
    run = TrainingRun(
        optimizing=is_tuning(argv),
        bounds=bounds,
        log_formats=log_formats,
        check_finite=check_finite or "error",
        resume_from=resume_from,
    )
    manager = rl_zoo3.train.ExperimentManager
    rl_zoo3.train.ExperimentManager = experiment_manager_class(run)  # type: ignore[misc]
    sys.argv = [prog, *with_default_num_threads(with_default_conf_file(argv))]
    heartbeats: AbstractContextManager[None] = nullcontext()
    if heartbeat_interval is not None:
        from sb3_pgx.common.heartbeat import studies_with_heartbeats

        max_trials = _option(argv, "--max-total-trials")
        # (a bad value is rl-zoo3's parser's to report)
        heartbeats = studies_with_heartbeats(
            heartbeat_interval, int(max_trials) if max_trials and max_trials.isdigit() else None
        )
    try:
        with sigterm_stops_training(run, prog), help_notes(prog, "train", argv), heartbeats:
            rl_zoo3.train.train()
    except KeyboardInterrupt:
        # Ctrl-C or SIGTERM before training started (during it, the zoo saves the model and returns), or Ctrl-C while
        # the model was being saved
        remove_unstarted_run(run)
        stop_signal = run.stop_signal or signal.SIGINT
        when = "while saving the model (the saved files may be incomplete)" if run.learning else "before training started"
        print(f"{prog}: stopped by {signal.Signals(stop_signal).name} {when}", file=sys.stderr)
        sys.exit(128 + stop_signal)
    except BaseException:
        remove_unstarted_run(run)
        raise
    else:
        if not run.learning:  # -optimize: the zoo's set-up env leaves an empty run folder, the trials log elsewhere
            remove_unstarted_run(run)
    finally:
        rl_zoo3.train.ExperimentManager = manager  # type: ignore[misc]


def enjoy(argv: Sequence[str], prog: str) -> None:
    """rl-zoo3's ``enjoy``, falling back to the best model or the latest checkpoint of a run that has no final model."""
    from functools import partial

    import rl_zoo3.enjoy
    import rl_zoo3.utils

    sys.argv = [prog, *with_default_num_threads(argv)]
    rl_zoo3.enjoy.get_model_path = partial(model_path_with_fallback, rl_zoo3.utils.get_model_path, prog)
    try:
        with help_notes(prog, "enjoy", argv):
            rl_zoo3.enjoy.enjoy()
    finally:
        rl_zoo3.enjoy.get_model_path = rl_zoo3.utils.get_model_path


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m sb3_pgx`` and the ``sb3-pgx`` console script."""
    args = list(sys.argv[1:] if argv is None else argv)
    prog = program_name()
    if not args or args[0] in ("-h", "--help"):
        print(usage(prog), end="", file=sys.stdout if args else sys.stderr)
        sys.exit(0 if args else 2)
    if args[0] == "--version":
        from sb3_pgx.version import __version__

        print(f"sb3-pgx {__version__}")
        sys.exit(0)
    command, rest = args[0], args[1:]
    if command not in {name for name, _ in COMMANDS}:
        choices = ", ".join(name for name, _ in COMMANDS)
        print(f"{prog}: error: unknown command {command!r} (choose from {choices}; see `{prog} --help`)", file=sys.stderr)
        sys.exit(2)
    require_zoo()

    from sb3_pgx.common.finite import NonFiniteError
    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    prog = f"{prog} {command}"
    saved_argv = sys.argv
    try:
        if command == "train":
            from sb3_pgx.common.atomic import install_atomic_saves

            install_atomic_saves()  # a run killed while saving keeps its previous checkpoint, never a half-written one
            with one_line_zoo_errors():
                train(rest, prog)
        elif command == "enjoy":
            with one_line_zoo_errors():
                enjoy(rest, prog)
        elif command == "evaluate":
            from sb3_pgx.evaluate import main as evaluate_main

            sys.exit(evaluate_main(rest, prog))
        else:
            from sb3_pgx.plotting import main as plot_main

            sys.exit(plot_main(rest, prog))
    except CommandLineError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        sys.exit(2)
    except NonFiniteError as error:
        print(f"{prog}: error: {error} (--check-finite warn: warn and go on)", file=sys.stderr)
        sys.exit(2)
    finally:
        sys.argv = saved_argv
