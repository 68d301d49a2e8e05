"""On-disk layout of a benchmark grid, shared by ``run.py`` (which writes it) and ``report.py`` (which reads it).

A grid ``NAME`` lives in ``<logs>/<NAME>/``::

    grid.json                       one entry per invocation of run.py (argv, date, requested runs)
    <algo>_<env>_s<seed>/           one folder per run, passed to the zoo as ``-f``
        run.json                    what is being run: algo, env, seed, budget, exact command, start time
        train.log                   stdout + stderr of the training subprocess (train.log.gz once it has finished)
        done.json                   written only when the run finished completely (run.py skips these)
        failed.json                 written when the run failed or was interrupted (run.py restarts these)
        <algo>/<env>_1/             rl-zoo3's experiment folder: evaluations.npz, *.monitor.csv, model, config

The logs are not committed: ``benchmarks/records.py`` turns each finished run into one run record (committed under
``benchmarks/records/<NAME>/``), from which reports are built and on which a fresh checkout resumes a grid.
"""

from __future__ import annotations

import gzip
import json
import os
import platform
import re
import resource
import shlex
import subprocess
import zipfile
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

GRID_FILE = "grid.json"
RUN_FILE = "run.json"
DONE_FILE = "done.json"
FAILED_FILE = "failed.json"
LOG_FILE = "train.log"
LOG_ARCHIVE = "train.log.gz"
REPO = Path(__file__).resolve().parent.parent


@dataclass(frozen=True, order=True)
class RunSpec:
    """One cell of the grid: an algorithm trained on an environment with a seed."""

    algo: str
    env: str
    seed: int

    @property
    def run_id(self) -> str:
        """Folder name of the run (``/`` in namespaced env ids such as ``ALE/Pong-v5`` becomes ``-``)."""
        return f"{self.algo}_{self.env.replace('/', '-')}_s{self.seed}"

    def label(self) -> str:
        return f"{self.algo} {self.env} s{self.seed}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunSpec:
        return cls(algo=str(data["algo"]), env=str(data["env"]), seed=int(data["seed"]))


def grid_dir(logs: Path, name: str) -> Path:
    return logs / name


def run_dir(logs: Path, name: str, spec: RunSpec) -> Path:
    return grid_dir(logs, name) / spec.run_id


def read_json(path: Path) -> dict[str, Any] | None:
    """Content of a JSON file, or ``None`` when it is missing or unreadable (e.g. half written)."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` atomically (temporary file + rename), so readers never see a partial file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n")
    os.replace(tmp, path)


def archive_log(folder: Path) -> None:
    """Compress a finished run's ``train.log`` into ``train.log.gz`` (about 10x smaller, so it can be committed)."""
    log = folder / LOG_FILE
    if log.is_file():
        with gzip.open(folder / LOG_ARCHIVE, "wb") as archive:
            archive.write(log.read_bytes())
        log.unlink()


def read_log(folder: Path) -> str:
    """A run's training log: ``train.log`` while it runs, ``train.log.gz`` after it finished ("" if neither)."""
    if (folder / LOG_FILE).is_file():
        return (folder / LOG_FILE).read_text(errors="replace")
    if (folder / LOG_ARCHIVE).is_file():
        return gzip.decompress((folder / LOG_ARCHIVE).read_bytes()).decode(errors="replace")
    return ""


def run_status(folder: Path) -> str:
    """``done``, ``failed``, ``incomplete`` (started, not finished: running or killed) or ``missing``."""
    if (folder / DONE_FILE).is_file():
        return "done"
    if (folder / FAILED_FILE).is_file():
        return "failed"
    if folder.is_dir():
        return "incomplete"
    return "missing"


def experiment_dir(folder: Path, algo: str) -> Path | None:
    """rl-zoo3's experiment folder ``<folder>/<zoo algo>/<env>_<id>`` (the newest one if several), if it exists.

    ``algo`` is the run's label; for a variant (``--variant LABEL=ALGO:FILE``) the zoo writes under the real
    algorithm's key, so any algorithm folder of the run is accepted.
    """
    candidates = [path for path in (folder / algo).glob("*_[0-9]*") if path.is_dir()]
    if not candidates:
        candidates = [path for path in folder.glob("*/*_[0-9]*") if path.is_dir()]
    return max(candidates, key=lambda path: path.stat().st_mtime) if candidates else None


#: top-level folders of the repository that recorded paths point into
REPO_FOLDERS = ("benchmarks", "hyperparams", "examples", "sb3_pgx")


def portable_path(arg: str) -> str:
    """An absolute path into a checkout of this repository relative to that checkout's root: this checkout's by its
    location, another's (a worktree, another machine) by its first top-level folder of the repository (a heuristic:
    ``/data/benchmarks/x`` becomes ``benchmarks/x`` too). Any other argument unchanged."""
    path = Path(arg)
    if not path.is_absolute():
        return arg
    if path.is_relative_to(REPO):
        return str(path.relative_to(REPO))
    anchor = next((i for i, part in enumerate(path.parts) if part in REPO_FOLDERS), None)
    return str(Path(*path.parts[anchor:])) if anchor is not None else arg


def relative_to_repo(path: Path | str) -> str:
    """``path`` (relative ones against the working directory) as reports name it: see :func:`portable_path`."""
    return portable_path(str(Path(path).resolve()))


#: an absolute path inside a command-line argument: the whole argument, or after ``KEY=`` or ``ALGO:``
_EMBEDDED_PATH = re.compile(r"(^|[=:])(/[^=:]+)$")


def portable_args(argv: list[str]) -> list[str]:
    """A recorded command as run from the repository's root, whichever checkout recorded it: paths into the checkout
    (also in ``ALGO=PATH`` and ``LABEL=ALGO:PATH`` arguments) made relative to it, and the interpreter shown as
    ``python``."""
    if not argv:
        return []
    program, *rest = argv
    if Path(program).is_absolute() and Path(program).name.startswith("python"):
        program = "python"
    return [program, *(_EMBEDDED_PATH.sub(lambda m: m[1] + portable_path(m[2]), arg) for arg in rest)]


def runs_from_repo_root(command: str) -> bool:
    """Whether a runner command names the runner as ``benchmarks/run.py``, i.e. was run from the repository's root."""
    return shlex.split(command)[1:2] == ["benchmarks/run.py"]


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity mask where the OS has one, else the CPU count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # macOS, Windows
        return os.cpu_count() or 1


def children_cpu_seconds() -> float:
    """User + system CPU seconds of all reaped child processes of this process so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def repo_relative_command(command: str) -> str:
    """:func:`portable_args` of a command recorded as one shell string."""
    return shlex.join(portable_args(shlex.split(command)))


def load_evaluation_data(exp_dir: Path | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(timesteps, returns, lengths)`` of every evaluation in ``evaluations.npz``, one row per evaluation and one
    column per episode (empty arrays when the file is absent or unreadable; lengths empty if not saved)."""
    empty = (np.zeros(0, dtype=np.int64), np.zeros((0, 0)), np.zeros((0, 0)))
    if exp_dir is None:
        return empty
    try:
        with np.load(exp_dir / "evaluations.npz") as data:
            timesteps = np.asarray(data["timesteps"], dtype=np.int64)
            results = np.asarray(data["results"], dtype=float)
            lengths = np.asarray(data["ep_lengths"]) if "ep_lengths" in data else np.zeros((len(timesteps), 0))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return empty
    if results.ndim != 2 or len(results) != len(timesteps):
        return empty
    return timesteps, results, lengths


def load_evaluations(exp_dir: Path | None) -> tuple[np.ndarray, np.ndarray]:
    """``(timesteps, mean return per evaluation)`` from ``evaluations.npz`` (empty arrays when absent)."""
    timesteps, results, _ = load_evaluation_data(exp_dir)
    return timesteps, results.mean(axis=1) if len(results) else np.zeros(0)


class _ZooConfigLoader(yaml.SafeLoader):
    """Safe YAML loader that also reads the ``OrderedDict`` tag rl-zoo3 writes into ``config.yml``."""


def _construct_ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> dict[str, Any]:
    pairs = loader.construct_sequence(node.value[0], deep=True) if isinstance(node, yaml.SequenceNode) else []
    return {key: value for key, value in pairs}


_ZooConfigLoader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict", _construct_ordered_dict)


def read_zoo_yaml(exp_dir: Path | None, filename: str) -> dict[str, Any]:
    """A YAML file rl-zoo3 saved in ``<exp_dir>/<env>/``: ``config.yml`` (hyperparameters used; its
    ``n_timesteps`` is the file's value, not ``-n``) or ``args.yml`` (parsed command line)."""
    if exp_dir is None:
        return {}
    for path in exp_dir.glob(f"*/{filename}"):
        try:
            data = yaml.load(path.read_text(), Loader=_ZooConfigLoader)  # a SafeLoader subclass
        except (OSError, yaml.YAMLError):
            continue
        if isinstance(data, dict):
            return data
    return {}


def trained_timesteps(exp_dir: Path | None) -> int | None:
    """``num_timesteps`` stored in the final model zip saved by the zoo (``None`` if there is no model)."""
    if exp_dir is None:
        return None
    for path in exp_dir.glob("*.zip"):
        if path.name.startswith(("best_model", "rl_model")):
            continue
        try:
            with zipfile.ZipFile(path) as archive:
                return int(json.loads(archive.read("data"))["num_timesteps"])
        except (OSError, KeyError, ValueError, zipfile.BadZipFile):
            continue
    return None


SOFTWARE = ("sb3-pgx", "stable-baselines3", "sb3-contrib", "rl-zoo3", "torch", "numpy", "gymnasium", "mujoco", "box2d")


def software_versions() -> dict[str, str]:
    """Versions of the packages a run's numbers depend on, and the CPU model: the same seed gives the same run only
    with the same software and, for MuJoCo's floating point, the same kind of CPU."""
    versions = {}
    for package in SOFTWARE:
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "not installed"
    versions["python"] = platform.python_version()
    versions["cpu"] = cpu_model()
    versions["commit"] = code_commit()
    return versions


def code_commit() -> str:
    """The git commit of the code the run imports (the working directory's checkout; "+dirty" when its package
    sources have uncommitted changes), so that a run can be traced to the code that made it."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "sb3_pgx", "hyperparams"], capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            names = [line.split(":", 1)[1].strip() for line in cpuinfo if line.startswith("model name")]
    except OSError:
        names = []
    return names[0] if names else platform.processor() or "unknown"


def rebuild_problem(rebuilt: Path, committed: Path) -> str:
    """'' if every report (``*.md``) rebuilt in folder ``rebuilt`` equals its committed copy in ``committed`` and every
    rebuilt plot is committed, else the first difference."""
    import difflib

    missing = sorted({p.name for p in rebuilt.glob("*.png")} - {p.name for p in committed.glob("*.png")})
    for path in sorted(rebuilt.rglob("*.md")):
        name = path.relative_to(rebuilt)
        if not (committed / name).is_file():
            return f"no committed report {name}"
        if missing:
            return f"plot {missing[0]} of the rebuild is not committed"
        diff = difflib.unified_diff(
            (committed / name).read_text().splitlines(), path.read_text().splitlines(), lineterm="", n=0
        )
        changed = [line for line in list(diff)[2:] if not line.startswith("@@")]
        if changed:
            return f"{name} differs from its rebuild in {len(changed)} line(s), first: {changed[0][:100]!r}"
    return ""
