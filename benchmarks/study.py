"""A benchmark study as data: ``benchmarks/studies/<name>.yml``, read, checked, and turned into runner arguments.

A study file names what is compared and how::

    title: PPG against PPO on LunarLander-v3
    variants:                     # run label -> zoo algorithm, optional hyperparameter file and overrides
      ppg: {algo: ppg}            # the file `train` picks: the bundled hyperparams/ppg.yml, else rl-zoo3's
      ppo: {algo: ppo, hyperparams: benchmarks/conf/ppo.yml}
      npg_reject: {algo: npg, overrides: {reject_bad_steps: "True"}}
    envs: [LunarLander-v3]
    seeds: [0, 1, 2]
    budget: 1000000               # or per env: {Hopper-v5: 500000, LunarLander-v3: 1000000}
    evaluation: {freq: 25000, episodes: 10}
    reference: ppo                # the variant the ratios are computed against (default: the first)
    thresholds: {LunarLander-v3: 200}
    report: comparison            # benchmarks/report.py (the default)

Override values are Python expressions without spaces, as for rl-zoo3's ``--hyperparams`` (``"'gradient'"`` is a
string). Paths are relative to the repository's root. ``report`` may also name another script of ``benchmarks/``
that takes ``--out`` (``{script: kfold_tables.py, args: [...]}``); such reports are built but not checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from grid import RunSpec

REPO = Path(__file__).resolve().parent.parent
STUDIES = Path(__file__).resolve().parent / "studies"
KEYS = {"title", "variants", "envs", "seeds", "budget", "evaluation", "reference", "thresholds", "report"}
VARIANT_KEYS = {"algo", "hyperparams", "overrides"}


class StudyError(ValueError):
    """A study file that cannot be read or is not valid: the message names the file and the key."""


@dataclass(frozen=True)
class Variant:
    """One run label: zoo algorithm ``algo`` with hyperparameter file ``hyperparams`` (``None``: the file ``train``
    picks, the bundled one or rl-zoo3's) and rl-zoo3 ``--hyperparams`` overrides (key -> Python expression)."""

    label: str
    algo: str
    hyperparams: str | None = None
    overrides: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Study:
    name: str
    title: str
    variants: tuple[Variant, ...]
    envs: tuple[str, ...]
    seeds: tuple[int, ...]
    budget: int | dict[str, int] | None
    eval_freq: int
    eval_episodes: int
    reference: str | None
    thresholds: dict[str, float]
    report: str | dict[str, Any]

    def run_specs(self) -> list[RunSpec]:
        """Every run of the study (variant label, env, seed)."""
        return [RunSpec(v.label, env, seed) for v in self.variants for env in self.envs for seed in self.seeds]

    @property
    def n_runs(self) -> int:
        return len(self.run_specs())

    def runner_args(self, jobs: int = 2, threads: int = 1) -> list[str]:
        """The ``benchmarks/run.py`` arguments that run this study (resuming what is done)."""
        args = ["--name", self.name, "--algos", *(v.label for v in self.variants), "--envs", *self.envs]
        args += ["--seeds", *map(str, self.seeds)]
        if isinstance(self.budget, dict):
            args += ["--budget", *(f"{env}={steps}" for env, steps in self.budget.items())]
        elif self.budget is not None:
            args += ["--n-timesteps", str(self.budget)]
        confs = [f"{v.algo}={v.hyperparams}" for v in self.variants if v.label == v.algo and v.hyperparams]
        variants = [
            f"{v.label}={v.algo}" + (f":{v.hyperparams}" if v.hyperparams else "") for v in self.variants if v.label != v.algo
        ]
        params = [f"{v.label}={' '.join(f'{k}:{x}' for k, x in v.overrides.items())}" for v in self.variants if v.overrides]
        for flag, values in (("--conf", confs), ("--variant", variants), ("--params", params)):
            if values:
                args += [flag, *values]
        args += ["--eval-freq", str(self.eval_freq), "--eval-episodes", str(self.eval_episodes)]
        return [*args, "--jobs", str(jobs), "--threads", str(threads), "--status-every", "600"]

    def report_args(self) -> tuple[str, list[str]]:
        """The report script (in ``benchmarks/``) and its arguments."""
        if self.report == "comparison":
            args = ["--name", self.name, "--reference", self.reference or self.variants[0].label]
            if self.thresholds:
                args += ["--threshold", *(f"{env}={value:g}" for env, value in self.thresholds.items())]
            return "report.py", args
        assert isinstance(self.report, dict)
        return str(self.report["script"]), [str(arg) for arg in self.report.get("args", [])]


def _require(condition: bool, where: str, message: str) -> None:
    if not condition:
        raise StudyError(f"{where}: {message}")


def _variant(label: str, data: Any, where: str) -> Variant:
    _require(isinstance(data, dict), where, f"variant {label!r} must be a mapping with 'algo'")
    _require(not (unknown := set(data) - VARIANT_KEYS), where, f"variant {label!r}: unknown key(s) {sorted(unknown)}")
    _require(isinstance(data.get("algo"), str), where, f"variant {label!r}: 'algo' (a zoo key) is required")
    hyperparams = data.get("hyperparams")
    if hyperparams is not None:
        _require((REPO / hyperparams).is_file(), where, f"variant {label!r}: no file {hyperparams}")
    _require(isinstance(data.get("overrides") or {}, dict), where, f"variant {label!r}: 'overrides' maps keys to values")
    overrides = {str(k): str(v) for k, v in (data.get("overrides") or {}).items()}
    spaced = [key for key, value in overrides.items() if any(c.isspace() for c in key + value)]
    _require(not spaced, where, f"variant {label!r}: override {spaced[:1]} has a space (write e.g. dict(a=[64,64]))")
    return Variant(label, data["algo"], hyperparams, overrides)


def load_study(name: str, folder: Path = STUDIES) -> Study:
    """Read and check ``<folder>/<name>.yml`` (``StudyError`` names the problem)."""
    path = folder / f"{name}.yml"
    where = str(path.relative_to(REPO)) if path.is_relative_to(REPO) else str(path)
    if not path.is_file():
        known = ", ".join(sorted(study_names(folder))) or "none"
        raise StudyError(f"no study {name!r} (known: {known})")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise StudyError(f"{where}: not valid YAML: {error}") from None
    _require(isinstance(data, dict), where, "a study file is a mapping")
    _require(not (unknown := set(data) - KEYS), where, f"unknown key(s) {sorted(unknown)}; allowed: {sorted(KEYS)}")
    for key in ("title", "variants", "envs", "seeds", "evaluation"):
        _require(key in data, where, f"{key!r} is required")
    _require(isinstance(data["variants"], dict) and data["variants"], where, "'variants' maps run labels to variants")
    bad_labels = [str(label) for label in data["variants"] if not str(label).replace("_", "").replace("-", "").isalnum()]
    _require(not bad_labels, where, f"variant label {bad_labels[:1]}: letters, digits, '_' and '-' only")
    variants = tuple(_variant(str(label), spec, where) for label, spec in data["variants"].items())
    envs, seeds = data["envs"], data["seeds"]
    _require(_distinct(envs, str), where, "'envs' is a list of distinct env ids")
    _require(_distinct(seeds, int), where, "'seeds' is a list of distinct integers")
    budget = data.get("budget")
    steps = list(budget.values()) if isinstance(budget, dict) else [budget]
    in_envs = not isinstance(budget, dict) or set(budget) <= set(envs)
    _require(
        budget is None or (in_envs and all(_is_int(n) and n > 0 for n in steps)),
        where,
        "'budget' is a positive integer, or a mapping from some of the study's envs to positive integers "
        "(the others keep their hyperparameter file's n_timesteps)",
    )
    evaluation = data["evaluation"]
    good_evaluation = isinstance(evaluation, dict) and all(_is_int(evaluation.get(key)) for key in ("freq", "episodes"))
    _require(good_evaluation, where, "'evaluation' needs integers freq and episodes")
    reference = data.get("reference")
    labels = [v.label for v in variants]
    _require(reference is None or reference in labels, where, f"'reference' {reference!r} is not a variant ({labels})")
    thresholds = data.get("thresholds") or {}
    good_thresholds = isinstance(thresholds, dict) and all(
        env in envs and isinstance(value, (int, float)) and not isinstance(value, bool) for env, value in thresholds.items()
    )
    _require(good_thresholds, where, "'thresholds' maps some of the study's envs to numbers")
    report = data.get("report", "comparison")
    good_report = report == "comparison" or (
        isinstance(report, dict) and isinstance(report.get("script"), str) and isinstance(report.get("args", []), list)
    )
    _require(good_report, where, "'report' is 'comparison' or {script: NAME.py, args: [...]}")
    return Study(
        name=name,
        title=str(data["title"]),
        variants=variants,
        envs=tuple(envs),
        seeds=tuple(seeds),
        budget=budget,
        eval_freq=int(evaluation["freq"]),
        eval_episodes=int(evaluation["episodes"]),
        reference=reference,
        thresholds={str(env): float(value) for env, value in thresholds.items()},
        report=report,
    )


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _distinct(values: Any, kind: type) -> bool:
    """A non-empty list of distinct values of type ``kind`` (``bool`` is not an ``int`` here)."""
    ok = isinstance(values, list) and values and all(isinstance(v, kind) and not isinstance(v, bool) for v in values)
    return bool(ok) and len(set(values)) == len(values)


def study_names(folder: Path = STUDIES) -> list[str]:
    return sorted(path.stem for path in folder.glob("*.yml"))
