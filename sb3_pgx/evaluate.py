"""``python -m sb3_pgx evaluate MODEL.zip --env ENV``: load any saved sb3-pgx or SB3 model and evaluate it."""

from __future__ import annotations

import base64
import json
import pickle
import pickletools
import re
import sys
import zipfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.utils import check_for_correct_spaces
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize, VecVideoRecorder

from sb3_pgx.common.typecheck import constructor_arguments

# constructor arguments that say nothing about which algorithm saved a zip
_GENERIC = {
    "self",
    "policy",
    "env",
    "_init_setup_model",
    "device",
    "verbose",
    "seed",
    "tensorboard_log",
    "policy_kwargs",
    "stats_window_size",
}


class EvaluationError(Exception):
    """A problem with the user's input (missing or corrupt zip, mismatching env): reported without a traceback."""


def known_algorithms() -> dict[str, type[BaseAlgorithm]]:
    """rl-zoo3's algorithms (SB3 and sb3-contrib) plus ours, by zoo key."""
    import rl_zoo3

    from sb3_pgx.zoo import ZOO_ALGOS

    return {**rl_zoo3.ALGOS, **ZOO_ALGOS}


def resolve_model_path(model_path: str | Path) -> Path:
    """``model_path``, or ``<model_path>.zip`` if only that exists (SB3's ``load`` accepts a path without ``.zip``)."""
    path = Path(model_path)
    zipped = path.with_name(path.name + ".zip")
    if not path.is_file() and path.suffix != ".zip" and zipped.is_file():
        return zipped
    return path


def _policy_class_name(policy: Any) -> str:
    """``module.Class`` of the policy class serialized in a zip's data (read from the pickle without importing it)."""
    if not isinstance(policy, dict):
        return ""
    module = str(policy.get("__module__", ""))
    try:
        strings = [arg for op, arg, _ in pickletools.genops(base64.b64decode(policy[":serialized:"])) if isinstance(arg, str)]
    except (KeyError, ValueError, TypeError):
        strings = []
    name = strings[1] if len(strings) >= 2 and strings[0] == module else ""
    return f"{module}.{name}" if name else module


def saved_attributes(path: Path) -> tuple[dict[str, Any], str]:
    """The attributes stored in a model zip's ``data`` entry, and the ``module.Class`` of its policy class."""
    if not path.is_file():
        tried = f" or {path.name}.zip" if path.suffix != ".zip" else ""
        raise EvaluationError(f"no model file at {path}{tried}")
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, UnicodeDecodeError) as error:
        raise EvaluationError(f"{path} is not a Stable-Baselines3 model zip ({error})") from None
    return data, _policy_class_name(data.get("policy_class"))


def saved_with(path: Path) -> str:
    """`` (saved with Stable-Baselines3 X; this is Y)`` when the zip's ``system_info.txt`` names another major
    version of SB3 than the one installed (SB3 1.x pickled gym spaces, 2.x gymnasium's), else ``""``."""
    import stable_baselines3

    try:
        with zipfile.ZipFile(path) as archive:
            info = archive.read("system_info.txt").decode(errors="replace")
    except (zipfile.BadZipFile, KeyError, OSError):
        return ""
    match = re.search(r"Stable-Baselines3:\s*(\d+)\.(\S+)", info)
    if match is None or match.group(1) == stable_baselines3.__version__.split(".")[0]:
        return ""
    return f" (saved with Stable-Baselines3 {match.group(1)}.{match.group(2)}; this is {stable_baselines3.__version__})"


#: arguments a subclass fixes when it calls its parent's constructor, which the zip records: DDPG is TD3 with these
FIXED_BY_SUBCLASS: dict[str, dict[str, Any]] = {
    "ddpg": {"policy_delay": 1, "target_noise_clip": 0.0, "target_policy_noise": 0.1}
}


def detect_algorithm(
    attributes: Mapping[str, Any] | set[str], policy_class: str, candidates: Mapping[str, type[BaseAlgorithm]]
) -> str:
    """The zoo key of the class whose constructor arguments the saved attributes cover best (most specific wins).

    SB3 does not store the algorithm's class in a zip, but it records every constructor argument an algorithm keeps as
    an attribute, so e.g. a PPG zip covers all of PPG's (and PPO's) arguments, while a PPO zip lacks PPG's. Between
    classes covered equally, the one that ships the saved policy class wins (RecurrentPPO over PPO, QR-DQN over DQN),
    then the one from the policy's package, then the one with more arguments. A subclass that only fixes some of its
    parent's arguments (DDPG, a TD3 without target smoothing or delay) is recognised by the values saved for them.
    """
    names = set(attributes)
    values = attributes if isinstance(attributes, Mapping) else {}
    policy_module = policy_class.rsplit(".", 1)[0]

    def score(cls: type[BaseAlgorithm]) -> tuple[float, bool, bool, int]:
        params = constructor_arguments(cls)[0] - _GENERIC
        aliases = {f"{policy.__module__}.{policy.__qualname__}" for policy in getattr(cls, "policy_aliases", {}).values()}
        same_package = cls.__module__.rsplit(".", 1)[0] == policy_module.rsplit(".", 1)[0]
        return (len(params & names) / max(len(params), 1), policy_class in aliases, same_package, len(params))

    best = max(candidates, key=lambda key: score(candidates[key]))
    for key, fixed in FIXED_BY_SUBCLASS.items():
        cls = candidates.get(key)
        if (
            cls is not None
            and key != best
            and issubclass(cls, candidates[best])
            and all(name in values and values[name] == value for name, value in fixed.items())
        ):
            return key
    return best


def find_vecnormalize(model_path: Path, env_id: str) -> Path | None:
    """The VecNormalize statistics saved for the model at ``model_path``, if any.

    Looked for beside the model, most specific first: ``<model>_vecnormalize.pkl``; for an SB3 checkpoint
    ``<prefix>_<N>_steps.zip``, ``<prefix>_vecnormalize_<N>_steps.pkl``; ``vecnormalize.pkl``; rl-zoo3's
    ``<env>/vecnormalize.pkl``; else the one ``*vecnormalize*.pkl``/``*vec_normalize*.pkl`` file there. Several of
    those, and none of the others, is an :class:`EvaluationError` (which statistics were meant is not clear).
    """
    folder, stem = model_path.parent, model_path.stem
    candidates = [folder / f"{stem}_vecnormalize.pkl"]
    checkpoint = re.fullmatch(r"(.*)_(\d+)_steps", stem)
    if checkpoint:
        candidates.append(folder / f"{checkpoint[1]}_vecnormalize_{checkpoint[2]}_steps.pkl")
    candidates += [folder / "vecnormalize.pkl", folder / env_id / "vecnormalize.pkl"]
    candidates.append(folder / env_id.replace("/", "-") / "vecnormalize.pkl")  # rl-zoo3's folder for ALE/Pong-v5
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    others = sorted(
        path
        for path in folder.glob("*.pkl")
        if re.search(r"vec_?normali[sz]e", path.name, re.IGNORECASE) and not _belongs_to_another_model(path, model_path)
    )
    if len(others) > 1:
        names = ", ".join(path.name for path in others)
        raise EvaluationError(
            f"several VecNormalize statistics beside {model_path.name} ({names}): choose with --vecnormalize FILE"
            " (or --no-vecnormalize)"
        )
    return others[0] if others else None


def _belongs_to_another_model(statistics: Path, model_path: Path) -> bool:
    """Whether ``statistics`` is named ``<other>_vecnormalize*.pkl`` after another model zip in the same folder."""
    match = re.match(r"(.+?)_vec_?normali[sz]e", statistics.name, re.IGNORECASE)
    if match is None or match.group(1) == model_path.stem:
        return False
    return (statistics.parent / f"{match.group(1)}.zip").is_file()


#: saved attributes that only training uses: a schedule that is a function (e.g. a lambda) is replaced by a
#: constant to load a zip without trusting it
TRAINING_ONLY = {
    "learning_rate": 0.0,
    "lr_schedule": lambda _progress: 0.0,
    "clip_range": lambda _progress: 0.0,
    "clip_range_vf": None,
    "exploration_schedule": lambda _progress: 0.0,
}
TRUST_HINT = "loading it would run that code; pass --trust (trust=True) only for a file you trust"


#: what reading a pickle that is not one (or is damaged) raises
UNREADABLE_PICKLE = (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError, TypeError, ValueError)


def refused_in(data: bytes, what: str, unreadable: str) -> str | None:
    """The callable outside the allowlist that pickle ``data`` names (``None``: it loads safely);
    ``EvaluationError`` with ``what`` + ``unreadable`` if it cannot be read at all."""
    from sb3_pgx.common.safe_load import refused_global

    try:
        return refused_global(data)
    except UNREADABLE_PICKLE as error:
        raise EvaluationError(f"{what} {unreadable} ({type(error).__name__}: {error})") from None


def untrusted_objects(path: Path, data: Mapping[str, Any]) -> dict[str, Any]:
    """SB3 ``custom_objects`` that let a zip load without running code it pickled: a stand-in for each training-only
    attribute whose pickle names a callable outside the allowlist; ``EvaluationError`` for any other such attribute."""
    custom: dict[str, Any] = {}
    for key, item in data.items():
        if not (isinstance(item, dict) and ":serialized:" in item):
            continue
        what = f"{path}: its saved {key!r}"
        refused = refused_in(base64.b64decode(item[":serialized:"]), what, "cannot be read")
        if refused is None:
            continue
        if key not in TRAINING_ONLY:
            raise EvaluationError(f"{what} names {refused}, which is not a known class{saved_with(path)}; {TRUST_HINT}")
        custom[key] = TRAINING_ONLY[key]
    return custom


def load_vecnormalize(path: Path, env: VecEnv, env_id: str, trust: bool = False) -> VecNormalize:
    """``VecNormalize.load`` for evaluation (statistics frozen, rewards as the env pays them), with clear errors;
    unless ``trust``, only after checking that the pickle names nothing outside the allowlist."""
    if not path.is_file():
        raise EvaluationError(f"no VecNormalize statistics file at {path}")
    if not trust and (refused := refused_in(path.read_bytes(), str(path), "is not a VecNormalize statistics file")):
        raise EvaluationError(f"{path} names {refused}, which is not a known class; {TRUST_HINT}")
    try:
        normalized = VecNormalize.load(str(path), env)
    except (AssertionError, ValueError) as error:  # check_shape_equal: statistics of another observation space
        raise EvaluationError(f"VecNormalize statistics {path} do not fit {env_id}: {error}") from None
    except UNREADABLE_PICKLE as error:
        raise EvaluationError(f"{path} is not a VecNormalize statistics file ({type(error).__name__}: {error})") from None
    normalized.training, normalized.norm_reward = False, False
    return normalized


def make_env(env_id: str, seed: int, render_mode: str | None) -> VecEnv:
    try:
        env = gym.make(env_id, render_mode=render_mode)
    except gym.error.Error as error:
        raise EvaluationError(f"cannot make env {env_id!r}: {error}") from None
    if render_mode is not None and render_mode not in env.metadata.get("render_modes", []):
        raise EvaluationError(f"{env_id} cannot render in mode {render_mode!r} (it offers {env.metadata.get('render_modes')})")
    env.reset(seed=seed)
    return DummyVecEnv([lambda: Monitor(env)])


def load_model(model_path: str | Path, algo: str | None = None, trust: bool = False) -> tuple[BaseAlgorithm, str]:
    """Load a saved model zip of any known algorithm: (model, zoo key); the class is detected unless ``algo`` given.

    Unless ``trust``, the zip's pickled attributes are checked first (:func:`untrusted_objects`): SB3 unpickles them,
    and a pickle can run code."""
    path = resolve_model_path(model_path)
    algorithms = known_algorithms()
    attributes, policy_module = saved_attributes(path)
    custom_objects = {} if trust else untrusted_objects(path, attributes)
    detected = detect_algorithm(attributes, policy_module, algorithms)
    if algo is None:
        algo = detected
    elif algo not in algorithms:
        raise EvaluationError(f"unknown --algo {algo!r}; known: {', '.join(sorted(algorithms))}")
    try:
        # loaded without env (SB3 would reset it); callers check it against theirs
        return algorithms[algo].load(path, device="cpu", custom_objects=custom_objects), algo
    except ImportError as error:  # with trust: a pickle naming a module that is not installed
        needs = (
            f"it needs the module {error.name!r}, not installed" if error.name else f"it needs what is not installed ({error})"
        )
        raise EvaluationError(f"cannot load {path}: {needs}{saved_with(path)}") from None
    except (ValueError, KeyError, AssertionError, TypeError, AttributeError, pickle.UnpicklingError) as error:
        hint = f"; it looks like a {detected} model (leave out --algo to detect it)" if detected != algo else ""
        raise EvaluationError(f"cannot load {path} as {algo}: {error}{saved_with(path)}{hint}") from None


def evaluate(
    model_path: str | Path,
    env_id: str,
    n_episodes: int = 10,
    deterministic: bool = True,
    algo: str | None = None,
    vecnormalize: str | Path | bool | None = None,
    seed: int = 0,
    video_folder: str | None = None,
    render: bool = False,
    log: Callable[[str], None] | None = None,
    trust: bool = False,
) -> tuple[float, float, float, float, str]:
    """Load ``model_path`` and evaluate it on ``env_id``: (mean return, std, mean length, std length, algo key).

    A zip and a VecNormalize file hold pickles, and unpickling can run code: unless ``trust``, they load only if
    their pickles name nothing but known classes (see :mod:`sb3_pgx.common.safe_load`).

    ``vecnormalize``: a statistics file, ``False`` for none, or ``None`` to use the one saved beside the model (see
    :func:`find_vecnormalize`). ``log`` receives a line saying which statistics were applied.
    """
    import sb3_pgx.envs  # noqa: F401 (registers the path-following environments)

    if n_episodes < 1:
        raise EvaluationError(f"the number of episodes must be at least 1, not {n_episodes}")
    if render and video_folder is not None:
        raise EvaluationError("choose one of --render (a window) and --video-folder (a file)")
    path = resolve_model_path(model_path)
    model, algo = load_model(path, algo, trust)
    if vecnormalize is False:
        stats, note = None, "none (--no-vecnormalize)"
    elif vecnormalize is None or vecnormalize is True or vecnormalize == "":
        stats = find_vecnormalize(path, env_id)
        note = str(stats) if stats else "none found beside the model (give --vecnormalize FILE if it was trained with them)"
    else:
        stats = Path(vecnormalize)
        note = str(stats)
    env = make_env(env_id, seed, "human" if render else "rgb_array" if video_folder is not None else None)
    try:
        if stats is not None:
            env = load_vecnormalize(stats, env, env_id, trust)
        if log is not None:
            log(f"VecNormalize statistics: {note}")
        if video_folder is not None:
            env = VecVideoRecorder(env, video_folder, record_video_trigger=lambda step: step == 0, video_length=10_000)
        try:
            check_for_correct_spaces(env, model.observation_space, model.action_space)
        except (ValueError, KeyError, AssertionError) as error:
            raise EvaluationError(f"cannot use {path} on {env_id}: {error}") from None
        returns, lengths = evaluate_policy(
            model, env, n_eval_episodes=n_episodes, deterministic=deterministic, return_episode_rewards=True
        )
    finally:
        env.close()
    return float(np.mean(returns)), float(np.std(returns)), float(np.mean(lengths)), float(np.std(lengths)), algo


def main(argv: Sequence[str] | None = None, prog: str | None = None) -> int:
    from sb3_pgx.cli import DEFAULT_NUM_THREADS, ArgumentParser, default_num_threads, plural, positive_int, program_name

    prog = prog or f"{program_name()} evaluate"
    parser = ArgumentParser(
        prog=prog,
        description="Load a saved model zip of any sb3-pgx, SB3 or sb3-contrib algorithm (the class is detected) and "
        "print its mean return over --n-episodes episodes of --env. A model zip and a VecNormalize file hold pickled "
        "Python objects, and unpickling can run code: unless --trust, they load only if their pickles name nothing "
        "but classes of SB3, sb3-contrib, sb3-pgx, rl-zoo3, Gymnasium's spaces and torch, and numpy arrays (a "
        "schedule that is a function is replaced by a constant: evaluation does not train).",
    )
    parser.add_argument("model", help="path of a saved model zip (.zip may be left out, as for SB3's load)")
    parser.add_argument("--env", required=True, help="Gymnasium env id")
    parser.add_argument("--n-episodes", type=positive_int, default=10, help="number of episodes (default: 10)")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--deterministic", dest="deterministic", action="store_true", default=True)
    group.add_argument("--stochastic", dest="deterministic", action="store_false")
    parser.add_argument("--algo", default=None, help="zoo key of the model's class (detected from the zip if omitted)")
    normalization = parser.add_mutually_exclusive_group()
    normalization.add_argument(
        "--vecnormalize", default=None, metavar="FILE", help="VecNormalize statistics (default: found beside the model)"
    )
    normalization.add_argument(
        "--no-vecnormalize", dest="vecnormalize", action="store_false", default=None, help="apply no VecNormalize statistics"
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--video-folder", default=None, help="record the first episode as a video in this folder")
    parser.add_argument("--render", action="store_true", help="show the episodes in a window (render_mode='human')")
    parser.add_argument(
        "--trust", action="store_true", help="load the files as SB3 does, whatever their pickles name (only files you trust)"
    )
    parser.add_argument(
        "--num-threads",
        type=int,
        default=default_num_threads(),
        help=f"torch threads (default: {DEFAULT_NUM_THREADS}, or torch's own choice when OMP_NUM_THREADS or "
        "MKL_NUM_THREADS is set; -1: torch's own choice)",
    )
    args = parser.parse_args(argv)
    if args.num_threads > 0:
        import torch

        torch.set_num_threads(args.num_threads)
    try:
        mean, std, length, length_std, algo = evaluate(
            args.model,
            args.env,
            args.n_episodes,
            args.deterministic,
            args.algo,
            args.vecnormalize,
            args.seed,
            args.video_folder,
            args.render,
            log=lambda line: print(f"{prog}: {line}", file=sys.stderr),
            trust=args.trust,
        )
    except EvaluationError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    model = resolve_model_path(args.model)
    episodes = plural(args.n_episodes, "episode")
    print(f"{model} ({algo}) on {args.env}, {episodes}, deterministic={args.deterministic}")
    print(f"mean return {mean:.2f} +/- {std:.2f}, mean episode length {length:.1f} +/- {length_std:.1f}")
    return 0
