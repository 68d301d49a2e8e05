"""Summarise a benchmark grid run by ``run.py``: a markdown table per env and PNG learning curves.

Example::

    python benchmarks/report.py --name lunar --reference ppo --threshold LunarLander-v3=200

writes ``benchmarks/results/lunar.md`` and ``benchmarks/results/lunar_<env>.png``. Runs that have not finished (still
running, failed, interrupted, not started) are listed as incomplete and left out of the statistics and curves.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import grid
import matplotlib
import numpy as np
import records
import stats
from grid import RunSpec

from sb3_pgx.plotting import fmt_steps, plot_learning_curves

matplotlib.use("Agg")  # before pyplot is imported (in plot_env): no display needed

BENCHMARKS_DIR = Path(__file__).resolve().parent
SNIPPETS = "snippets"  # <out>/snippets/<name>.md: the report's headline, for the README and the docs

#: Return thresholds for the "steps to threshold" column, used when ``--threshold`` does not give one.
#: Classic control and Box2D: Gymnasium's own ``reward_threshold`` ("solved"), except Pendulum-v1 which has none
#: (-200 is the usual "swings up and balances" level). MuJoCo: Gymnasium's thresholds (e.g. Hopper 3800) are rarely
#: reached within a 1M-step budget, so we use levels a well-tuned PPO reaches within ~1M steps instead. Envs not listed
#: fall back to Gymnasium's ``reward_threshold`` when the env registers one.
DEFAULT_THRESHOLDS: dict[str, float] = {
    "CartPole-v1": 475.0,
    "Acrobot-v1": -100.0,
    "MountainCar-v0": -110.0,
    "MountainCarContinuous-v0": 90.0,
    "Pendulum-v1": -200.0,
    "LunarLander-v3": 200.0,
    "LunarLanderContinuous-v3": 200.0,
    "BipedalWalker-v3": 300.0,
    **{f"Hopper-v{v}": 2500.0 for v in (4, 5)},
    **{f"Walker2d-v{v}": 3000.0 for v in (4, 5)},
    **{f"HalfCheetah-v{v}": 3000.0 for v in (4, 5)},
    **{f"Ant-v{v}": 3000.0 for v in (4, 5)},
    **{f"InvertedPendulum-v{v}": 950.0 for v in (4, 5)},
    **{f"InvertedDoublePendulum-v{v}": 9100.0 for v in (4, 5)},
}


@dataclass
class RunResult:
    """One run of the study and its deterministic evaluation curve (mean return of each evaluation)."""

    spec: RunSpec
    status: str  # done (a run record exists) or missing (requested by the runner, no record: not finished)
    record: dict[str, Any]  # the run record (benchmarks/records.py), empty when missing
    timesteps: np.ndarray
    returns: np.ndarray

    @classmethod
    def from_record(cls, record: dict[str, Any]) -> RunResult:
        evaluations = record["evaluations"]
        returns = [float(np.mean(episodes)) for episodes in evaluations["returns"]]
        spec = RunSpec(record["algo"], record["env"], int(record["seed"]))
        return cls(spec, "done", record, np.asarray(evaluations["timesteps"], dtype=np.int64), np.asarray(returns))

    @classmethod
    def missing(cls, spec: RunSpec) -> RunResult:
        return cls(spec, "missing", {}, np.zeros(0, dtype=np.int64), np.zeros(0))

    @property
    def complete(self) -> bool:
        return self.status == "done" and len(self.returns) > 0

    def final(self) -> float:
        return float(self.returns[-1])

    def last_mean(self, n: int = 3) -> float:
        return float(np.mean(self.returns[-n:]))

    def steps_to(self, threshold: float | None) -> int | None:
        """First evaluation timestep at which the mean evaluation return is >= ``threshold``."""
        if threshold is None:
            return None
        reached = np.flatnonzero(self.returns >= threshold)
        return int(self.timesteps[reached[0]]) if len(reached) else None

    def describe_incomplete(self) -> str:
        text = "no record: not finished" if self.status == "missing" else "no evaluation"
        return f"{self.spec.algo} s{self.spec.seed} ({text})"


@dataclass
class AlgoSummary:
    """Statistics over the complete runs (seeds) of one algo on one env."""

    algo: str
    runs: list[RunResult] = field(default_factory=list)
    incomplete: list[RunResult] = field(default_factory=list)

    def finals(self) -> np.ndarray:
        return np.array([run.final() for run in self.runs])

    def last3(self) -> np.ndarray:
        return np.array([run.last_mean(3) for run in self.runs])

    def steps_to(self, threshold: float | None) -> list[int]:
        """Steps to threshold of the seeds that reached it."""
        return [steps for run in self.runs if (steps := run.steps_to(threshold)) is not None]

    def steps_per_second(self) -> float | None:
        values = [run.record["steps_per_second"] for run in self.runs if run.record.get("steps_per_second")]
        return float(np.mean(values)) if values else None

    def steps_per_cpu_second(self) -> float | None:
        """Trained steps per second of the run's own CPU time: unlike steps/s, independent of what shared the cores
        (None unless every run recorded its CPU time)."""
        records = [run.record for run in self.runs]
        if not records or not all(r.get("cpu_seconds") and r.get("trained_timesteps") for r in records):
            return None
        return float(np.mean([r["trained_timesteps"] / r["cpu_seconds"] for r in records]))


# ---------------------------------------------------------------------------------------------------------------------
# Loading


def parse_env_values(items: Iterable[str], flag: str = "--threshold") -> dict[str, float]:
    """``["LunarLander-v3=200", ...]`` -> ``{"LunarLander-v3": 200.0}`` (the values of option ``flag``)."""
    values = {}
    for item in items:
        env, sep, value = item.rpartition("=")
        if not sep or not env:
            raise SystemExit(f"{flag} expects ENV=VALUE, got {item!r}")
        values[env] = float(value)
    return values


def threshold_for(env: str, overrides: dict[str, float]) -> tuple[float | None, str]:
    """(threshold, where it comes from) for ``env``."""
    if env in overrides:
        return overrides[env], "--threshold"
    if env in DEFAULT_THRESHOLDS:
        return DEFAULT_THRESHOLDS[env], "default"
    try:
        import gymnasium

        value = gymnasium.spec(env).reward_threshold
    except Exception:  # unknown / unregistered env: no threshold
        value = None
    return (float(value), "Gymnasium reward_threshold") if value is not None else (None, "none")


def reference_threshold(reference: AlgoSummary | None) -> tuple[float | None, str]:
    """(threshold, where it comes from): the reference's final return, mean over its seeds, so that "steps to
    threshold" reads as the steps each variant needs to reach the reference's final return."""
    if reference is None or not reference.runs:
        return None, "none: the reference has no complete run"
    return float(np.mean(reference.finals())), f"the final return of `{reference.algo}`, mean over its seeds"


def load_runs(
    records_dir: Path, name: str, planned: list[RunSpec] | None = None, runs_from: dict[str, str] | None = None
) -> tuple[list[RunResult], list[dict[str, Any]]]:
    """The study's runs and its runner invocations: every run of ``planned`` (the study file's) or, without it, every
    run a runner invocation requested, and every recorded run; a run without a record is listed as missing.
    ``runs_from`` (variant label -> study) names the variants whose planned runs are recorded under another study;
    the invocations of that study that trained some of them follow the study's own, each with its ``"study"``."""
    recorded, invocations = records.load(records_dir, name)
    borrowed_records, borrowed_invocations = records.load_runs_from(records_dir, runs_from or {}, planned or [])
    runs = {RunSpec(r["algo"], r["env"], int(r["seed"])): RunResult.from_record(r) for r in recorded + borrowed_records}
    # (the runs a runner invocation of this study requested; the borrowed invocations' runs are the other study's)
    requested = [RunSpec.from_dict(run) for invocation in invocations for run in invocation.get("runs", [])]
    for spec in [*(planned or []), *requested]:
        runs.setdefault(spec, RunResult.missing(spec))
    order = list(dict.fromkeys([*(planned or []), *requested, *runs]))
    return [runs[spec] for spec in order], invocations + borrowed_invocations


def study_of(name: str) -> Any:
    """The study file of grid ``name`` (``None`` for a grid run without one)."""
    from study import StudyError, load_study

    try:
        return load_study(name)
    except StudyError:
        return None


def published_scores(references: dict[str, Any], env: str) -> list[str]:
    """Lines for the numbers other projects published on ``env`` (a reference's ``scores``: env -> variant ->
    [mean, std, steps]), each with its source."""
    lines = []
    for reference in references.values():
        for algo, (mean, std, steps) in (reference.get("scores") or {}).get(env, {}).items():
            lines.append(f"- `{algo}`: {mean:g} ± {std:g} at {fmt_steps(steps)} steps ({reference['source']}).")
    return (
        ["Published elsewhere (other env versions and settings: compare the order of magnitude):", "", *lines, ""]
        if lines
        else []
    )


def summarize(runs: list[RunResult], reference: str) -> dict[str, dict[str, AlgoSummary]]:
    """env -> algo -> summary; envs in order of appearance, the reference algo first."""
    table: dict[str, dict[str, AlgoSummary]] = {}
    for run in runs:
        summary = table.setdefault(run.spec.env, {}).setdefault(run.spec.algo, AlgoSummary(run.spec.algo))
        (summary.runs if run.complete else summary.incomplete).append(run)
    for env, algos in table.items():
        table[env] = dict(sorted(algos.items(), key=lambda item: item[0] != reference))
    return table


# ---------------------------------------------------------------------------------------------------------------------
# Formatting


def fmt_mean_std(values: np.ndarray) -> str:
    return f"{values.mean():.1f} ± {values.std():.1f}" if len(values) else "—"


def fmt_ratio(value: float | None, reference: float | None) -> str:
    return f"{value / reference:.2f}x" if value is not None and reference else "—"


def fmt_return_vs(value: np.ndarray, reference: np.ndarray) -> str:
    """Ratio of mean final returns; the difference when either mean is <= 0 (a ratio would mislead)."""
    if not len(value) or not len(reference):
        return "—"
    if reference.mean() > 0 and value.mean() > 0:
        return f"{value.mean() / reference.mean():.2f}x"
    return f"Δ {value.mean() - reference.mean():+.1f}"


def fmt_seeds(summary: AlgoSummary) -> str:
    return f"{len(summary.runs)}" + (f" (+{len(summary.incomplete)} incomplete)" if summary.incomplete else "")


def fmt_steps_to(summary: AlgoSummary, threshold: float | None) -> str:
    if threshold is None or not summary.runs:
        return "—"
    steps = summary.steps_to(threshold)
    mean = fmt_steps(float(np.mean(steps))) if steps else "not reached"
    return f"{mean} ({len(steps)}/{len(summary.runs)})"


def mean_or_none(values: list[int]) -> float | None:
    return float(np.mean(values)) if values else None


# ---------------------------------------------------------------------------------------------------------------------
# Curves


def plot_env(env: str, summaries: dict[str, AlgoSummary], threshold: float | None, title: str, path: Path) -> bool:
    """Mean ± std (over seeds) of the evaluation return vs timesteps, one line per algo; False if nothing to plot."""
    groups = {s.algo: [(run.timesteps, run.returns) for run in s.runs] for s in summaries.values()}
    return plot_learning_curves(groups, title, path, threshold)


# ---------------------------------------------------------------------------------------------------------------------
# Markdown


def env_table(summaries: dict[str, AlgoSummary], reference: str, threshold: float | None) -> list[str]:
    """The markdown table of one env: one row per algo, ratios against ``reference``."""
    thr = f"{threshold:g}" if threshold is not None else "threshold"
    header = [
        "algo",
        "seeds",
        "final eval return",
        "mean of last 3 evals",
        f"steps to ≥ {thr}",
        "steps/s",
        "steps/CPU-s",
        f"final vs {reference}",
        f"steps to {thr} vs {reference}",
        f"steps/s vs {reference}",
        f"steps/CPU-s vs {reference}",
    ]
    lines = ["| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    ref = summaries.get(reference)
    for summary in summaries.values():
        sps, cpu_sps = summary.steps_per_second(), summary.steps_per_cpu_second()
        if summary.algo == reference:
            ratios = ["(ref)"] * 4
        elif ref is None:
            ratios = ["—"] * 4
        else:
            ratios = [
                fmt_return_vs(summary.finals(), ref.finals()),
                fmt_ratio(mean_or_none(summary.steps_to(threshold)), mean_or_none(ref.steps_to(threshold))),
                fmt_ratio(sps, ref.steps_per_second()),
                fmt_ratio(cpu_sps, ref.steps_per_cpu_second()),
            ]
        cells = [
            summary.algo,
            fmt_seeds(summary),
            fmt_mean_std(summary.finals()),
            fmt_mean_std(summary.last3()),
            fmt_steps_to(summary, threshold),
            f"{sps:.0f}" if sps is not None else "—",
            f"{cpu_sps:.0f}" if cpu_sps is not None else "—",
            *ratios,
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def describe_budget(runs: list[RunResult]) -> list[str]:
    """Bullet points on budget, evaluation protocol, seeds, hyperparameter files and dates."""
    done = [run for run in runs if run.complete]
    records = [run.record for run in done]

    def values(key: str) -> str:
        found = sorted({str(record.get(key)) for record in records if record.get(key) is not None}, key=_natural)
        return ", ".join(found) if found else "?"

    lines = [
        f"- Budget: {values('n_timesteps')} environment steps per run "
        f"({len(done)} complete runs of {len(runs)}; seeds {', '.join(sorted({str(r.spec.seed) for r in runs}))}).",
        f"- Evaluation: every {values('effective_eval_freq')} steps (`--eval-freq {values('eval_freq')}`), "
        f"{values('eval_episodes')} episodes, deterministic actions (rl-zoo3's EvalCallback).",
    ]
    files = sorted({f"{r.spec.algo}: `{r.record.get('hyperparams_file') or 'rl-zoo3 default'}`" for r in done})
    if files:
        lines.append(f"- Hyperparameter files: {'; '.join(files)}.")
    started = sorted(record["started_at"] for record in records if record.get("started_at"))
    finished = sorted(record["finished_at"] for record in records if record.get("finished_at"))
    if started and finished:
        lines.append(f"- Runs trained between {started[0]} and {finished[-1]}.")
    lines += describe_load(records)
    commits = sorted({str(record.get("commit")) for record in records})
    if commits:
        lines.append(f"- Code: commit {', '.join(f'`{commit[:12]}`' for commit in commits)}.")
    return lines


def describe_load(records: list[dict[str, Any]]) -> list[str]:
    """The machine's load while the runs trained, and a warning for runs that shared the CPUs with more runnable
    processes than there were CPUs (their steps/s and CPU-time ratios are then unreliable)."""
    loads = [(r["load_average"]["mean"], r["cpu_count"]) for r in records if r.get("load_average") and r.get("cpu_count")]
    if not loads:
        return ["- Machine load while training: not recorded (runs made before the runner recorded it)."] if records else []
    means = [mean for mean, _ in loads]
    line = f"- Machine load while training: mean load average {min(means):.2f}–{max(means):.2f} on {loads[0][1]} CPUs"
    line += f" ({len(loads)} of {len(records)} runs recorded it)."
    contended = sum(mean > cpus + 0.5 for mean, cpus in loads)
    if contended:
        line += f" **{contended} run(s) trained under contention** (load above the CPU count): read their speeds with care."
    return [line]


def _natural(text: str) -> tuple[int, float | str]:
    """Sort key putting numbers (in numeric order) before other strings."""
    try:
        return 0, float(text)
    except ValueError:
        return 1, text


def invoked_from(invocation: dict[str, Any]) -> str:
    """Where a runner command was run: the repository's root when it names the runner as ``benchmarks/run.py``."""
    if grid.runs_from_repo_root(invocation["command"]):
        return "from the repository's root"
    return f"cwd {grid.portable_path(invocation['cwd'])}" if invocation.get("cwd") else "cwd unknown"


def borrowed(invocation: dict[str, Any]) -> str:
    """What a comment on another study's invocation says: whose runs it trained."""
    return f"; from study `{invocation['study']}`" if "study" in invocation else ""


def describe_commands(invocations: list[dict[str, Any]], runs: list[RunResult]) -> list[str]:
    lines = ["## Commands", ""]
    if invocations:
        then = ", then those of the studies whose runs this one borrows" if any("study" in i for i in invocations) else ""
        lines += [f"Runner invocations (`benchmarks/run.py`, in order{then}; finished runs are skipped when resuming):"]
        lines += ["", "```sh"]
        lines += [f"{inv['command']}  # {inv.get('date', '')}, {invoked_from(inv)}{borrowed(inv)}" for inv in invocations]
        lines += ["```", ""]
        machines = sorted({inv["machine"] for inv in invocations if inv.get("machine")})
        jobs = sorted({str(inv.get("jobs")) for inv in invocations})
        lines += [f"Machine: {'; '.join(machines) or '?'}; parallel runs (`--jobs`): {', '.join(jobs)}.", ""]
    commands = [shlex.join(run.record["command"]) for run in runs if run.complete and run.record.get("command")]
    if commands:
        lines += ["<details><summary>Training command of every run (RUN: its run folder)</summary>", ""]
        lines += ["```sh", *commands, "```", "</details>", ""]
    return lines


def uncertainty_table(summaries: dict[str, AlgoSummary], reference: str) -> list[str]:
    """Final returns with 95% bootstrap CIs over seeds: mean, IQM, and the probability of improving on ``reference``."""
    header = ["algo", "runs", "final return: mean [95% CI]", "IQM [95% CI]", f"P(final > {reference}'s) [95% CI]"]
    lines = ["| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    ref = summaries.get(reference)
    for summary in summaries.values():
        finals = summary.finals()
        if not len(finals):
            continue
        if summary.algo == reference:
            improvement = "(ref)"
        elif ref is None or not ref.runs:
            improvement = "—"
        else:
            improvement = stats.probability_of_improvement(finals, ref.finals()).format(2)
        cells = [summary.algo, str(len(finals)), stats.mean(finals).format(), stats.iqm(finals).format(), improvement]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def across_envs(
    table: dict[str, dict[str, AlgoSummary]], reference: str, random_scores: dict[str, float] | None = None
) -> list[str]:
    """Across the envs, per algo: the probability of improving on ``reference`` averaged over envs (runs resampled
    within each env; it needs no normalisation), and, given a random policy's return on every env, the IQM of the
    final returns normalised to random 0 and the reference's mean 1. Only for algos with the same number of
    complete runs on every env."""
    if len(table) < 2:
        return []
    normalise = bool(random_scores) and all(env in (random_scores or {}) for env in table)
    algos = list(dict.fromkeys(algo for summaries in table.values() for algo in summaries))
    what = f"averaged over the {len(table)} envs"
    if normalise:
        what += (
            f", and the interquartile mean of final returns normalised per env to 0 for a random policy and 1 for"
            f" `{reference}`'s mean over its runs (a fixed constant: its own spread is not in the interval)"
        )
    lines = [
        "## Across envs",
        "",
        f"Probability that a run improves on a `{reference}` run of the same env, {what}; with 95% stratified"
        " bootstrap CIs (Agarwal et al. 2021):",
        "",
        f"| algo | runs per env | P(final > {reference}'s) [95% CI] |" + (" normalised IQM [95% CI] |" if normalise else ""),
        "|---|---:|---:|" + ("---:|" if normalise else ""),
    ]
    for algo in algos:
        if algo == reference and not normalise:
            continue
        pairs = [(summaries.get(algo), summaries.get(reference)) for summaries in table.values()]
        counts = {len(s.runs) if s is not None else 0 for s, _ in pairs}
        ref_counts = {len(r.runs) if r is not None else 0 for _, r in pairs}
        reason = ""
        if 0 in ref_counts:
            reason = f"`{reference}` has no complete run on some env"
        elif 0 in counts:
            reason = "no complete run on some env"
        elif len(counts) != 1 or len(ref_counts) != 1:
            reason = "needs the same number of complete runs on every env"
        if reason:
            lines.append(f"| {algo} | — | — ({reason}) |" + (" — |" if normalise else ""))
            continue
        scores = np.column_stack([s.finals() for s, _ in pairs])  # type: ignore[union-attr]
        ref_scores = np.column_stack([r.finals() for _, r in pairs])  # type: ignore[union-attr]
        improvement = "(ref)" if algo == reference else stats.probability_of_improvement(scores, ref_scores).format(2)
        row = f"| {algo} | {counts.pop()} | {improvement} |"
        if normalise:
            assert random_scores is not None
            zero = np.array([random_scores[env] for env in table])
            scale = ref_scores.mean(axis=0) - zero
            # a reference no better than random gives no scale: no normalised score
            row += (
                f" {stats.iqm((scores - zero) / scale).format(2)} |"
                if np.all(scale > 0)
                else " — (reference not above random) |"
            )
        lines.append(row)
    return [*lines, ""]


NOTES = """## How to read the tables

- Each evaluation is the mean return of the evaluation episodes with deterministic actions; *final* is the last
  evaluation of each run, *mean of last 3 evals* averages its last three evaluations. Both are then given as
  mean ± std over seeds (std with ddof=0). Only complete runs count; incomplete ones are listed under the table.
- *Steps to ≥ T*: first evaluation timestep at which a run's evaluation return is ≥ T, averaged over the seeds that
  reached it, followed by (seeds that reached it / complete seeds).
- *steps/s*: training budget / wall-clock seconds of the whole training subprocess (startup and evaluation episodes
  included), averaged over seeds; runs executed `--jobs` at a time on the same machine.
- *95% CI*: percentile bootstrap over seeds (10,000 resamples, fixed seed; Agarwal et al. 2021, "Deep
  Reinforcement Learning at the Edge of the Statistical Precipice"). *IQM* is the interquartile mean (with fewer than
  4 runs it equals the mean); *P(final > ref's)* is the probability that a run's final return beats a reference
  run's (ties count half). With 3 seeds these intervals are wide: read them before the point estimates.
- Ratios are algo / reference: for the final return > 1 is better (shown as a difference Δ when either mean return
  is ≤ 0, where a ratio would mislead); for steps to threshold < 1 is faster (means over the seeds that reached it,
  so compare the counts too); for steps/s > 1 is faster.
"""


def render_markdown(
    name: str,
    folder: Path,
    invocations: list[dict[str, Any]],
    runs: list[RunResult],
    table: dict[str, dict[str, AlgoSummary]],
    thresholds: dict[str, tuple[float | None, str]],
    plots: dict[str, str],
    reference: str,
    random_scores: dict[str, float] | None = None,
    references: dict[str, Any] | None = None,
    runs_from: dict[str, str] | None = None,
) -> str:
    source = grid.relative_to_repo(folder)
    lines = [f"# Benchmark `{name}`", "", f"Report built from the run records in `{source}`.", ""]
    for label, other in (runs_from or {}).items():
        where = grid.relative_to_repo(folder.parent / other)
        lines += [f"The runs of `{label}` are study `{other}`'s, trained once for both (records in `{where}`).", ""]
    lines += [*describe_budget(runs), ""]
    lines += [f"Reference algorithm for the ratios: `{reference}`.", ""]
    for env, summaries in table.items():
        threshold, source = thresholds[env]
        lines += [f"## {env}", ""]
        lines += [f"Threshold: {threshold:g} ({source})." if threshold is not None else "No threshold for this env.", ""]
        lines += [*env_table(summaries, reference, threshold), ""]
        lines += [*uncertainty_table(summaries, reference), ""]
        lines += published_scores(references or {}, env)
        incomplete = [run.describe_incomplete() for summary in summaries.values() for run in summary.incomplete]
        if incomplete:
            lines += [f"Incomplete runs (not counted): {'; '.join(incomplete)}.", ""]
        if env in plots:
            lines += [f"![{env} learning curves]({plots[env]})", ""]
    lines += across_envs(table, reference, random_scores)
    lines += describe_commands(invocations, runs)
    lines.append(NOTES)
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------------------------


#: a headline's text when the reference and another variant have no complete runs on a common env
NO_HEADLINE = "no complete runs of the reference and another variant yet"


def headline_pairs(
    table: dict[str, dict[str, AlgoSummary]], reference: str, variants: list[str]
) -> Iterator[tuple[str, str, AlgoSummary, AlgoSummary, str]]:
    """(env, variant, its summary, the reference's, budget) for each of ``variants`` (default: all but the reference)
    with complete runs on an env where the reference has some: what a headline compares."""
    for env, summaries in table.items():
        ref = summaries.get(reference)
        for algo, summary in summaries.items():
            if algo == reference or (variants and algo not in variants) or ref is None or not summary.runs or not ref.runs:
                continue
            budgets = sorted({int(run.record["n_timesteps"]) for run in summary.runs if run.record.get("n_timesteps")})
            yield env, algo, summary, ref, "/".join(fmt_steps(budget) for budget in budgets)


def headline(table: dict[str, dict[str, AlgoSummary]], reference: str, variants: list[str]) -> str:
    """One line for the docs: each ``variants``' final return against the reference's on every env, their ratio and
    the probability of improvement with its 95% CI (all variants but the reference by default)."""
    parts = []
    for env, algo, summary, ref, steps in headline_pairs(table, reference, variants):
        improvement = stats.probability_of_improvement(summary.finals(), ref.finals()).format(2)
        speed = fmt_ratio(summary.steps_per_cpu_second(), ref.steps_per_cpu_second())
        parts.append(
            f"{env}, {steps} steps: `{algo}` {fmt_mean_std(summary.finals())} vs `{reference}`'s "
            f"{fmt_mean_std(ref.finals())} ({fmt_return_vs(summary.finals(), ref.finals())}; "
            f"P(better) {improvement}; steps per CPU-second {speed}; {len(summary.runs)} vs {len(ref.runs)} seeds)"
        )
    return "; ".join(parts) if parts else NO_HEADLINE


def brief_headline(table: dict[str, dict[str, AlgoSummary]], reference: str, variants: list[str]) -> str:
    """The headline in a few words, for the README's table: per env, each variant's mean final return as a ratio
    of the reference's (a difference where a mean is <= 0) with the probability of improvement, and the budgets and
    seeds they rest on (once if every pair shares them, else per pair)."""
    pairs = list(headline_pairs(table, reference, variants))
    if not pairs:
        return NO_HEADLINE
    named = len({algo for _, algo, *_ in pairs}) > 1
    budgets = {steps for *_, steps in pairs}
    seed_counts = {n for _, _, summary, ref, _ in pairs for n in (len(summary.runs), len(ref.runs))}
    per_env: dict[str, list[str]] = {}
    for env, algo, summary, ref, steps in pairs:
        details = [f"P(better) {stats.probability_of_improvement(summary.finals(), ref.finals()).value:.2f}"]
        if len(seed_counts) > 1:
            details.append(f"{len(summary.runs)} vs {len(ref.runs)} seeds")
        text = fmt_return_vs(summary.finals(), ref.finals())
        if named:
            text = f"`{algo}` {text}"
        if len(budgets) > 1:
            text += f" at {steps} steps"
        per_env.setdefault(env, []).append(f"{text} ({', '.join(details)})")
    where = f" at {budgets.pop()} steps" if len(budgets) == 1 else ""  # (what every pair shares, said once)
    if len(seed_counts) == 1:
        n_seeds = seed_counts.pop()
        where += f", {n_seeds} seed{'s' if n_seeds > 1 else ''}"
    who = "final return" if named else f"`{pairs[0][1]}`'s final return"
    results = "; ".join(f"{env} {', '.join(texts)}" for env, texts in per_env.items())
    return f"{who} vs `{reference}`'s{where}: {results}"


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description="Markdown table + learning-curve PNGs for a study's run records.")
    parser.add_argument("--name", required=True, help="grid name (as given to run.py)")
    parser.add_argument("--reference", default="ppo", help="algo the ratios are computed against")
    parser.add_argument("--threshold", nargs="+", action="extend", default=[], metavar="ENV=VALUE")
    parser.add_argument(
        "--threshold-from-reference",
        action="store_true",
        help="each env's threshold is the reference's final return (mean over its seeds): steps to reach it",
    )
    parser.add_argument("--records", type=Path, default=records.RECORDS, help="run records (default benchmarks/records)")
    parser.add_argument(
        "--logs", type=Path, help="first record the finished runs of <LOGS>/<name>/ (a grid run.py wrote) into --records"
    )
    parser.add_argument("--out", type=Path, default=BENCHMARKS_DIR / "results")
    parser.add_argument("--headline", nargs="*", default=[], help="variants of the headline snippet (default: all)")
    parser.add_argument("--random", nargs="+", default=[], metavar="ENV=VALUE", help="a random policy's return per env")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.logs is not None:
        records.collect(args.name, args.logs.resolve(), args.records)
    study = study_of(args.name)
    runs_from = study.runs_from if study else {}
    runs, invocations = load_runs(args.records, args.name, study.run_specs() if study else None, runs_from)
    if not any(run.complete for run in runs):
        print(f"no run records in {args.records / args.name}", file=sys.stderr)
        return 1
    table = summarize(runs, args.reference)
    overrides = parse_env_values(args.threshold)
    thresholds = {env: threshold_for(env, overrides) for env in table}
    if args.threshold_from_reference:
        thresholds = {env: reference_threshold(summaries.get(args.reference)) for env, summaries in table.items()}
    args.out.mkdir(parents=True, exist_ok=True)
    plots = {}
    for env, summaries in table.items():
        png = f"{args.name}_{env.replace('/', '-')}.png"
        if plot_env(env, summaries, thresholds[env][0], f"{env} ({args.name})", args.out / png):
            plots[env] = png
    markdown_path = args.out / f"{args.name}.md"
    folder = args.records / args.name
    random_scores = parse_env_values(args.random, "--random")
    references = study.references if study else {}
    markdown = render_markdown(
        args.name,
        folder,
        invocations,
        runs,
        table,
        thresholds,
        plots,
        args.reference,
        random_scores,
        references,
        runs_from,
    )
    markdown_path.write_text(markdown)
    snippet = args.out / SNIPPETS / f"{args.name}.md"
    snippet.parent.mkdir(exist_ok=True)
    snippet.write_text(headline(table, args.reference, args.headline) + "\n")
    brief = args.out / SNIPPETS / f"{args.name}_brief.md"  # (quoted in the README)
    brief.write_text(brief_headline(table, args.reference, args.headline) + "\n")
    n_complete = sum(run.complete for run in runs)
    print(f"{markdown_path}: {n_complete}/{len(runs)} complete runs, {len(plots)} plot(s) in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
