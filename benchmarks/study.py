"""A benchmark study as data: ``benchmarks/studies/<name>.yml``, read, checked, and turned into runner arguments.

A study file names what is compared and how::

    title: PPG against PPO on LunarLander-v3
    variants:                     # run label -> zoo algorithm, optional hyperparameter file and overrides
      ppg: {algo: ppg}            # the file `train` picks: the bundled hyperparams/ppg.yml, else rl-zoo3's
      ppo: {algo: ppo, hyperparams: benchmarks/conf/ppo.yml}
      npg_reject: {algo: npg, overrides: {reject_bad_steps: "True"}}
      k2: {algo: ppo_kfold, overrides: {n_folds: 2}, env_overrides: {Hopper-v5: {baseline_net_arch: "[256,256]"}}}
    envs: [LunarLander-v3]
    seeds: [0, 1, 2]
    budget: 1000000               # or per env: {Hopper-v5: 500000, LunarLander-v3: 1000000}
    evaluation: {freq: 25000, episodes: 10}
    reference: ppo                # the variant the ratios are computed against (default: the first)
    thresholds: {LunarLander-v3: 200}   # or `reference`: each env's mean final return of the reference variant
    report: comparison            # benchmarks/report.py (the default)
    references:                   # numbers from elsewhere that a report shows beside ours, each with its source
      paper: {source: "Authors, Title (year), Table 1", ...}
    headline: [ppg]               # the variants of the report's one-line headline (default: all but the reference)
    random_scores: {LunarLander-v3: -191.0}   # a random policy's return (benchmarks/random_scores.py): with one
                                  # for every env, reports aggregate scores normalised to random 0, reference 1
    after_run: {script: path_following.py, args: [evaluate-run]}   # run after each finished run, with its folder

A variant written ``ppg: {runs_from: ppg_minatar}`` is another study's variant of the same label, and its runs are
that study's: they are trained once, by that study, and both reports read their records. It takes the other study's
algorithm, file and overrides; the budget, the evaluation and ``after_run`` must be the same in both studies, its envs
and seeds must be some of the other study's, and the study's report must be ``comparison`` (an ablation whose
reference is the main comparison's run).

Override values are Python expressions without spaces, as for rl-zoo3's ``--hyperparams`` (``"'gradient'"`` is a
string); ``env_overrides`` adds overrides for one env's runs. Paths are relative to the repository's root.
``report`` may also name another script of ``benchmarks/`` that takes ``--records`` and ``--out``
(``{script: kfold_tables.py, args: [...]}``), be a list of reports, or say that the study's runs are reported in
another study's report (``{in: kfold}``). ``after_run`` names a script of ``benchmarks/`` that the runner calls
after each finished run, with the run folder as its last argument; what it writes to ``after_run.json`` there goes
into the run's record (e.g. the path-following evaluation of the trained model on held-out paths).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml
from grid import RunSpec

BENCHMARKS = Path(__file__).resolve().parent
REPO = BENCHMARKS.parent
STUDIES = BENCHMARKS / "studies"
KEYS = {
    "title",
    "variants",
    "envs",
    "seeds",
    "budget",
    "evaluation",
    "reference",
    "thresholds",
    "report",
    "references",
    "headline",
    "random_scores",
    "after_run",
}
VARIANT_KEYS = {"algo", "hyperparams", "overrides", "env_overrides", "envs"}
BORROWED_KEYS = {"runs_from", "envs"}  # a variant whose runs are another study's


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
    env_overrides: dict[str, dict[str, str]] = field(default_factory=dict)
    envs: tuple[str, ...] | None = None  # the study's envs this variant runs on (None: all)
    runs_from: str | None = None  # the study whose runs of this variant these are (None: this study trains them)

    def runs_on(self, envs: tuple[str, ...]) -> tuple[str, ...]:
        """The envs of ``envs`` (a study's or a tuning's) this variant runs on, in their order."""
        return tuple(env for env in envs if env in (self.envs or envs))

    def overrides_for(self, env: str) -> dict[str, str]:
        """The ``--hyperparams`` overrides of this variant's runs on ``env``."""
        return {**self.overrides, **self.env_overrides.get(env, {})}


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
    thresholds: dict[str, float] | str  # env -> return, or "reference" (the reference variant's mean final return)
    reports: tuple[str | dict[str, Any], ...]  # "comparison" or {script, args}; empty when reported in another study
    reported_in: str | None = None  # the study whose report shows this study's runs
    references: dict[str, Any] = field(default_factory=dict)
    headline: tuple[str, ...] = ()  # the variants the headline snippet compares with the reference (default: all)
    random_scores: dict[str, float] = field(default_factory=dict)  # env -> a random policy's return (score 0)
    after_run: tuple[str, ...] = ()  # a benchmarks/ script and its arguments, run after each finished run

    def run_specs(self) -> list[RunSpec]:
        """Every run of the study (variant label, env, seed), those of its variants with ``runs_from`` too."""
        return [RunSpec(v.label, env, seed) for v in self.variants for env in self.variant_envs(v) for seed in self.seeds]

    @property
    def runs_from(self) -> dict[str, str]:
        """Variant label -> the study whose runs of that variant are this study's too (they are trained there)."""
        return {v.label: v.runs_from for v in self.variants if v.runs_from}

    def records_study(self, spec: RunSpec) -> str:
        """The study under whose records the run ``spec`` is kept."""
        return self.runs_from.get(spec.algo, self.name)

    def budget_of(self, env: str) -> int | None:
        """The steps of a run on ``env`` (``None``: its hyperparameter file's n_timesteps)."""
        return self.budget.get(env) if isinstance(self.budget, dict) else self.budget

    def variant_envs(self, variant: Variant) -> tuple[str, ...]:
        """The envs ``variant`` runs on, in the study's order."""
        return variant.runs_on(self.envs)

    def variant(self, label: str) -> Variant:
        return next(v for v in self.variants if v.label == label)

    @property
    def n_runs(self) -> int:
        return len(self.run_specs())

    def runner_invocations(
        self,
        jobs: int = 2,
        threads: int = 1,
        variants: list[str] | None = None,
        seeds: list[int] | None = None,
        envs: list[str] | None = None,
    ) -> list[list[str]]:
        """The ``benchmarks/run.py`` arguments that run this study (resuming what is done): one invocation per set
        of envs that variants run on (the runner trains every label on every env it is given). ``variants``,
        ``seeds`` and ``envs`` pick a part of the study, e.g. the cells a headline rests on first."""
        for what, picked, known in (
            ("variants", variants, self.labels),
            ("seeds", seeds, self.seeds),
            ("envs", envs, self.envs),
        ):
            unknown = [value for value in picked or () if value not in known]
            _require(not unknown, f"study {self.name!r}", f"no {what} {unknown} (known: {list(known)})")
        elsewhere = {label: other for label, other in self.runs_from.items() if label in (variants or ())}
        _require(
            not elsewhere,
            f"study {self.name!r}",
            "; ".join(
                f"the runs of {label!r} are those of study {other!r}: run them there" for label, other in elsewhere.items()
            ),
        )
        groups: dict[tuple[str, ...], list[Variant]] = {}
        for variant in self.variants:
            variant_envs = tuple(env for env in self.variant_envs(variant) if envs is None or env in envs)
            if (variants is None or variant.label in variants) and variant_envs and variant.runs_from is None:
                groups.setdefault(variant_envs, []).append(variant)
        chosen = [seed for seed in self.seeds if seeds is None or seed in seeds]
        return [self._runner_args(group, envs, chosen, jobs, threads) for envs, group in groups.items()]

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(v.label for v in self.variants)

    def _runner_args(
        self, variants: list[Variant], envs: tuple[str, ...], seeds: list[int], jobs: int, threads: int
    ) -> list[str]:
        args = ["--name", self.name, "--algos", *(v.label for v in variants), "--envs", *envs]
        args += ["--seeds", *map(str, seeds)]
        if isinstance(self.budget, dict):
            args += ["--budget", *(f"{env}={steps}" for env, steps in self.budget.items() if env in envs)]
        elif self.budget is not None:
            args += ["--n-timesteps", str(self.budget)]
        confs = [f"{v.algo}={v.hyperparams}" for v in variants if v.label == v.algo and v.hyperparams]
        labels = [f"{v.label}={v.algo}" + (f":{v.hyperparams}" if v.hyperparams else "") for v in variants]
        labels = [label for label, v in zip(labels, variants) if v.label != v.algo]
        params = [f"{v.label}={_overrides(v.overrides)}" for v in variants if v.overrides]
        params += [f"{v.label}@{env}={_overrides(o)}" for v in variants for env, o in v.env_overrides.items() if o]
        for flag, values in (("--conf", confs), ("--variant", labels), ("--params", params)):
            if values:
                args += [flag, *values]
        args += ["--eval-freq", str(self.eval_freq), "--eval-episodes", str(self.eval_episodes)]
        if self.after_run:
            args += ["--after-run", " ".join(self.after_run)]
        return [*args, "--jobs", str(jobs), "--threads", str(threads), "--status-every", "600"]

    def report_args(self) -> list[tuple[str, list[str]]]:
        """Each report script (in ``benchmarks/``) and its arguments."""
        scripts = []
        for report in self.reports:
            if report == "comparison":
                args = ["--name", self.name, "--reference", self.reference or self.variants[0].label]
                if self.thresholds == "reference":
                    args += ["--threshold-from-reference"]
                elif isinstance(self.thresholds, dict) and self.thresholds:
                    args += ["--threshold", *(f"{env}={value:g}" for env, value in self.thresholds.items())]
                if self.headline:
                    args += ["--headline", *self.headline]
                if self.random_scores:
                    args += ["--random", *(f"{env}={value:g}" for env, value in self.random_scores.items())]
                scripts.append(("report.py", args))
            else:
                assert isinstance(report, dict)
                scripts.append((str(report["script"]), [str(arg) for arg in report.get("args", [])]))
        return scripts

    def record_problems(self, record: dict[str, Any]) -> list[str]:
        """Why a run record is not a run of this study ([] when it is): its run, zoo algorithm, budget and evaluation
        must be the study's, and it must have trained with the variant's file and overrides, or, where the variant
        names its file, with the configuration that file and the overrides give today (a renamed file, or a setting
        that moved from the file into the overrides)."""
        spec = RunSpec(str(record["algo"]), str(record["env"]), int(record["seed"]))
        where = f"record {record.get('run_id', spec.run_id)}"
        if spec not in self.run_specs():
            return [f"{where}: not one of the study's runs"]
        variant, env = self.variant(spec.algo), spec.env
        budget = self.budget_of(env)
        expected = {
            "zoo algorithm": (record.get("zoo_algo"), variant.algo),
            "evaluation": ((record.get("eval_freq"), record.get("eval_episodes")), (self.eval_freq, self.eval_episodes)),
        }
        if budget is not None:
            expected["budget"] = (record.get("n_timesteps"), budget)
        wanted = expected_config(variant, env)
        if wanted is None or wanted != record.get("config"):
            expected["overrides"] = (record.get("params"), [f"{k}:{v}" for k, v in variant.overrides_for(env).items()])
            if variant.hyperparams is not None:
                expected["hyperparameter file"] = (record.get("hyperparams_file"), variant.hyperparams)
            elif wanted is not None:  # the file `train` picks has changed since the run
                changed = sorted(
                    k for k in set(wanted) | set(record.get("config") or {}) if wanted.get(k) != record["config"].get(k)
                )
                expected["configuration"] = (f"other {', '.join(changed)}", "the entry of today's file")
        return [f"{where}: {what} {got!r}, the study's {want!r}" for what, (got, want) in expected.items() if got != want]


def hyperparameter_file(variant: Variant, env: str) -> Path | None:
    """The file a run of ``variant`` on ``env`` trains from: the variant's, else the one ``train`` picks (ours, else
    rl-zoo3's)."""
    if variant.hyperparams is not None:
        return REPO / variant.hyperparams
    from sb3_pgx.cli import with_default_conf_file

    argv = with_default_conf_file(["--algo", variant.algo, "--env", env])
    if "--conf-file" in argv:
        return Path(argv[argv.index("--conf-file") + 1])
    import rl_zoo3

    zoo_file = Path(rl_zoo3.__file__).parent / "hyperparams" / f"{variant.algo}.yml"
    return zoo_file if zoo_file.is_file() else None


def expected_config(variant: Variant, env: str) -> dict[str, Any] | None:
    """The hyperparameters rl-zoo3 saves (``config.yml``) for a run of ``variant`` on ``env`` from its file today
    (``None`` when the file or its entry for ``env`` is not found)."""
    import ast

    path = hyperparameter_file(variant, env)
    entries = (yaml.safe_load(path.read_text()) or {}) if path is not None else {}
    if env not in entries and "default" not in entries:
        return None
    config = dict(entries.get(env, entries.get("default", {})))
    for key, value in variant.overrides_for(env).items():
        try:
            config[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            config[key] = value
    return config


def _overrides(overrides: dict[str, str]) -> str:
    return " ".join(f"{key}:{value}" for key, value in overrides.items())


def _require(condition: bool, where: str, message: str) -> None:
    if not condition:
        raise StudyError(f"{where}: {message}")


def _overrides_of(data: Any, where: str, what: str) -> dict[str, str]:
    _require(isinstance(data or {}, dict), where, f"{what} maps keys to values")
    overrides = {str(k): str(v) for k, v in (data or {}).items()}
    spaced = [key for key, value in overrides.items() if any(c.isspace() for c in key + value)]
    _require(not spaced, where, f"{what}: override {spaced[:1]} has a space (write e.g. dict(a=[64,64]))")
    return overrides


def _variant(label: str, data: Any, where: str, envs: list[str], runs_from: bool = True) -> Variant:
    """One variant of a study file (or, with ``runs_from=False``, of a tuning file, which trains every variant)."""
    _require(isinstance(data, dict), where, f"variant {label!r} must be a mapping with 'algo'")
    _require(runs_from or "runs_from" not in data, where, f"variant {label!r}: 'runs_from' is for study files only")
    if "runs_from" in data:
        _require(
            set(data) <= BORROWED_KEYS and isinstance(data["runs_from"], str),
            where,
            f"variant {label!r}: with 'runs_from' (a study's name) only 'envs' may be given, the rest is that study's",
        )
        return Variant(label, "", envs=_only_envs(data, label, where, envs), runs_from=data["runs_from"])
    _require(not (unknown := set(data) - VARIANT_KEYS), where, f"variant {label!r}: unknown key(s) {sorted(unknown)}")
    _require(isinstance(data.get("algo"), str), where, f"variant {label!r}: 'algo' (a zoo key) is required")
    hyperparams = data.get("hyperparams")
    if hyperparams is not None:
        _require((REPO / hyperparams).is_file(), where, f"variant {label!r}: no file {hyperparams}")
    overrides = _overrides_of(data.get("overrides"), where, f"variant {label!r}: 'overrides'")
    per_env = data.get("env_overrides") or {}
    _require(
        isinstance(per_env, dict) and set(per_env) <= set(envs),
        where,
        f"variant {label!r}: 'env_overrides' maps some of the study's envs to overrides",
    )
    env_overrides = {
        str(env): _overrides_of(o, where, f"variant {label!r}: env_overrides of {env}") for env, o in per_env.items()
    }
    return Variant(label, data["algo"], hyperparams, overrides, env_overrides, _only_envs(data, label, where, envs))


def _only_envs(data: dict[str, Any], label: str, where: str, envs: list[str]) -> tuple[str, ...] | None:
    only = data.get("envs")
    _require(
        only is None or (_distinct(only, str) and set(only) <= set(envs)),
        where,
        f"variant {label!r}: 'envs' is a list of some of the study's envs",
    )
    return tuple(only) if only else None


def _with_settings_of_runs_from(study: Study, folder: Path, where: str) -> Study:
    """``study`` with each ``runs_from`` variant given the settings of that study's variant of the same label, after
    checking that those runs are runs of ``study`` too (budget, evaluation, after_run, envs and seeds)."""
    variants = []
    for variant in study.variants:
        if variant.runs_from is None:
            variants.append(variant)
            continue
        name, label = variant.runs_from, variant.label
        what = f"variant {label!r}: 'runs_from' {name!r}"
        others = [other for other in study_names(folder) if other != study.name]
        _require(name in others, where, f"{what} is not another study (known: {', '.join(others) or 'none'})")
        # the comparison report reads the borrowed records; the other report scripts read a study's own only
        _require(study.reports == ("comparison",), where, f"{what}: only a study with the comparison report can borrow runs")
        try:
            other = load_study(name, folder, resolve_runs_from=False)
        except StudyError as error:
            raise StudyError(f"{where}: {what}: {error}") from None
        _require(label in other.labels, where, f"{what} has no variant {label!r}")
        source = other.variant(label)
        _require(source.runs_from is None, where, f"{what}: there, too, its runs are another study's")
        envs, source_envs = study.variant_envs(variant), other.variant_envs(source)
        missing = [env for env in envs if env not in source_envs]
        _require(not missing, where, f"{what} does not run it on {missing} (give the variant 'envs' of {list(source_envs)})")
        seeds = [seed for seed in study.seeds if seed not in other.seeds]
        _require(not seeds, where, f"{what} has no seeds {seeds}")
        for env in envs:
            budgets = (study.budget_of(env), other.budget_of(env))
            _require(budgets[0] == budgets[1], where, f"{what} has another budget on {env}: {budgets[1]}, here {budgets[0]}")
        evaluations = [(s.eval_freq, s.eval_episodes) for s in (study, other)]
        _require(
            evaluations[0] == evaluations[1],
            where,
            f"{what} has another evaluation: (freq, episodes) {evaluations[1]}, here {evaluations[0]}",
        )
        _require(study.after_run == other.after_run, where, f"{what} has another after_run: {list(other.after_run)}")
        env_overrides = {env: o for env, o in source.env_overrides.items() if env in envs}
        borrowed = Variant(label, source.algo, source.hyperparams, source.overrides, env_overrides, envs, name)
        variants.append(borrowed)
    return replace(study, variants=tuple(variants))


def _reports(data: Any, where: str, studies: list[str]) -> tuple[tuple[str | dict[str, Any], ...], str | None]:
    """(reports, reported_in) of a study's ``report`` value."""
    if isinstance(data, dict) and set(data) == {"in"}:
        _require(data["in"] in studies, where, f"'report': no study {data['in']!r} to be reported in")
        return (), str(data["in"])
    reports = tuple(data) if isinstance(data, list) else (data,)

    def valid(report: Any) -> bool:
        if report == "comparison":
            return True
        ok = isinstance(report, dict) and set(report) <= {"script", "args"} and isinstance(report.get("script"), str)
        return ok and isinstance(report.get("args", []), list) and (BENCHMARKS / report["script"]).is_file()

    _require(
        bool(reports) and all(valid(r) for r in reports),
        where,
        "'report' is 'comparison', {script: NAME.py, args: [...]} (a script of benchmarks/), a list of these, or {in: STUDY}",
    )
    return reports, None


def _references(data: Any, where: str) -> dict[str, Any]:
    _require(isinstance(data or {}, dict), where, "'references' maps names to reference data")
    for name, reference in (data or {}).items():
        _require(
            isinstance(reference, dict) and isinstance(reference.get("source"), str),
            where,
            f"reference {name!r} needs a 'source' (authors, title, year, table)",
        )
        scores = reference.get("scores", {})
        good = isinstance(scores, dict) and all(
            isinstance(by_variant, dict)
            and all(isinstance(v, list) and len(v) == 3 and all(_is_number(x) for x in v) for v in by_variant.values())
            for by_variant in scores.values()
        )
        _require(good, where, f"reference {name!r}: 'scores' maps envs to {{variant: [mean, std, steps]}}")
    return dict(data or {})


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def load_study(name: str, folder: Path = STUDIES, resolve_runs_from: bool = True) -> Study:
    """Read and check ``<folder>/<name>.yml`` (``StudyError`` names the problem); ``resolve_runs_from``: give the
    variants with ``runs_from`` the settings of that study's variant (else they keep an empty ``algo``)."""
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
    envs, seeds = data["envs"], data["seeds"]
    _require(_distinct(envs, str), where, "'envs' is a list of distinct env ids")
    variants = tuple(_variant(str(label), spec, where, envs) for label, spec in data["variants"].items())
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
    good_thresholds = thresholds == "reference" or (
        isinstance(thresholds, dict) and all(env in envs and _is_number(value) for env, value in thresholds.items())
    )
    _require(
        good_thresholds,
        where,
        "'thresholds' maps some of the study's envs to numbers, or is 'reference' (the reference's final return)",
    )
    random_scores = data.get("random_scores") or {}
    good_random = isinstance(random_scores, dict) and all(
        env in envs and _is_number(value) for env, value in random_scores.items()
    )
    _require(good_random, where, "'random_scores' maps some of the study's envs to a random policy's return")
    reports, reported_in = _reports(data.get("report", "comparison"), where, study_names(folder))
    headline = data.get("headline") or []
    _require(
        isinstance(headline, list) and all(label in labels for label in headline),
        where,
        f"'headline' is a list of variants ({labels})",
    )
    after_run = data.get("after_run")
    good_after = after_run is None or (
        isinstance(after_run, dict)
        and set(after_run) <= {"script", "args"}
        and isinstance(after_run.get("script"), str)
        and (BENCHMARKS / after_run["script"]).is_file()
        and all(isinstance(arg, (str, int, float)) and " " not in str(arg) for arg in after_run.get("args", []))
    )
    _require(good_after, where, "'after_run' is {script: <a script in benchmarks/>, args: [words without spaces]}")
    study = Study(
        name=name,
        title=str(data["title"]),
        variants=variants,
        envs=tuple(envs),
        seeds=tuple(seeds),
        budget=budget,
        eval_freq=int(evaluation["freq"]),
        eval_episodes=int(evaluation["episodes"]),
        reference=reference,
        thresholds=thresholds if isinstance(thresholds, str) else {str(env): float(v) for env, v in thresholds.items()},
        reports=reports,
        reported_in=reported_in,
        references=_references(data.get("references"), where),
        headline=tuple(headline),
        random_scores={str(env): float(value) for env, value in random_scores.items()},
        after_run=(str(after_run["script"]), *map(str, after_run.get("args", []))) if after_run else (),
    )
    return _with_settings_of_runs_from(study, folder, where) if resolve_runs_from else study


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _distinct(values: Any, kind: type) -> bool:
    """A non-empty list of distinct values of type ``kind`` (``bool`` is not an ``int`` here)."""
    ok = isinstance(values, list) and values and all(isinstance(v, kind) and not isinstance(v, bool) for v in values)
    return bool(ok) and len(set(values)) == len(values)


def study_names(folder: Path = STUDIES) -> list[str]:
    return sorted(path.stem for path in folder.glob("*.yml"))
