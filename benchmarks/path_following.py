"""Path-following benchmark: learned agents against the classical controllers on held-out paths, from run records.

    python -m benchmarks run path_following       # trains the study; after each run, `evaluate-run` drives its model
    python benchmarks/path_following.py controllers --study path_following   # the controllers, once per condition
    python -m benchmarks report path_following    # training curves, and this script's `report` of the path metrics

Subcommands:

* ``evaluate-run RUN_FOLDER``: drives the final model of a finished run (``<env>.zip``) over ``--n-paths`` paths,
  reset seeds ``--first-seed`` and up (100000: never a training reset, which rl-zoo3 seeds from the run seed), on
  the env the run trained on with its ``env_kwargs`` (for a run trained with ``normalize``, the observations are
  normalised with its final VecNormalize statistics); writes ``RUN_FOLDER/after_run.json`` (per-path completion,
  mean and max cross-track error, effort, collision, and the trajectories of the first two paths), which the run
  record keeps. The runner calls it after each finished run of a study with ``after_run``.
* ``controllers --study NAME``: the classical controllers (pure pursuit and the PID on ``PathFollowing-v0``, the
  fixed gains on ``PathFollowingPID-v0``, each with the gains tuned for the robot) on every condition the study's
  runs trained under, the same paths; writes ``benchmarks/records/NAME/controllers/<condition>.json``.
* ``report --name NAME --records DIR --out DIR``: ``NAME_paths.md`` and one trajectory plot per condition.
* ``disturbances --out DIR``: where the fixed tuned gains' error under the ``"realistic"`` preset comes from: the
  same held-out paths with no disturbance, the whole preset, the preset without each of its disturbances and each
  disturbance alone; writes ``DIR/path_following_disturbances.md``.

A condition is what the robot meets: its ``robot``, ``disturbances`` and ``n_obstacles`` (the other env keywords
keep their defaults in the studies). Learners and controllers are compared within a condition.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import grid
import gymnasium as gym
import numpy as np
import torch as th
from records import AFTER_RUN_FILE

import sb3_pgx  # noqa: F401  (registers the envs and our algorithms' classes)
from sb3_pgx.envs import (
    EpisodeResult,
    FeedbackLinearizedPIDController,
    FixedGainsPolicy,
    PurePursuitController,
    run_episode,
)

BENCHMARKS = Path(__file__).resolve().parent
RECORDS = BENCHMARKS / "records"

CONTROLLERS = "controllers"  # records/<study>/controllers/<condition>.json
CONDITION_KEYS = ("robot", "disturbances", "n_obstacles")
DRAWN = 2  # trajectories kept of the first paths
CONTROL_ENV, GAINS_ENV = "PathFollowing-v0", "PathFollowingPID-v0"


def condition_of(env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The condition keywords of an env (its registration's keywords, e.g. ``PathFollowingMujoco-v0``'s robot, then
    ``env_kwargs``), defaults filled in."""
    merged = {"robot": "kinematic", "disturbances": None, "n_obstacles": 0, **gym.spec(env_id).kwargs, **env_kwargs}
    return {key: merged[key] for key in CONDITION_KEYS}


def condition_name(condition: dict[str, Any]) -> str:
    """A short name: ``kinematic``, ``kinematic-realistic``, ``mujoco-obstacles3``, ``kinematic-disturbed<digest>`` ..."""
    parts = [str(condition["robot"])]
    disturbances = condition["disturbances"]
    if isinstance(disturbances, str):
        parts.append(disturbances)
    elif disturbances is not None:
        digest = hashlib.sha1(json.dumps(disturbances, sort_keys=True).encode()).hexdigest()[:6]
        parts.append(f"disturbed{digest}")
    if condition["n_obstacles"]:
        parts.append(f"obstacles{condition['n_obstacles']}")
    return "-".join(parts)


def episode_metrics(results: list[EpisodeResult]) -> dict[str, list]:
    """Per-path metrics, rounded for the record (errors to 0.01 mm)."""
    return {
        "success": [bool(r.success) for r in results],
        "mean_cross_track": [round(r.mean_cross_track, 5) for r in results],
        "max_cross_track": [round(r.max_cross_track, 5) for r in results],
        "mean_effort": [round(r.mean_effort, 5) for r in results],
        "collision": [bool(r.collision) for r in results],
    }


def evaluation(policy_for: Any, env_id: str, env_kwargs: dict[str, Any], seeds: list[int]) -> dict[str, Any]:
    """Per-path metrics of the policy ``policy_for(env)`` (a controller's ``for_env``, or a trained model) on ``seeds``."""
    env = gym.make(env_id, **env_kwargs)
    policy = policy_for(env)
    try:
        results = [run_episode(policy, env, seed=seed) for seed in seeds]
    finally:
        env.close()
    return {
        "env": env_id,
        "env_kwargs": env_kwargs,
        "seeds": [seeds[0], len(seeds)],
        "per_path": episode_metrics(results),
        "drawn": [np.round(r.trajectory, 4).tolist() for r in results[:DRAWN]],
    }


def run_env_kwargs(exp_dir: Path) -> dict[str, Any]:
    """The env keywords a run trained with: its YAML entry's ``env_kwargs`` and ``--env-kwargs`` (rl-zoo3's files)."""
    merged: dict[str, Any] = {}
    for name in ("config.yml", "args.yml"):
        merged.update(grid.read_zoo_yaml(exp_dir, name).get("env_kwargs") or {})
    return merged


def evaluate_run(folder: Path, n_paths: int, first_seed: int) -> int:
    """Drive the final model of the trained run in ``folder`` (the runner's: ``run.json`` and rl-zoo3's experiment
    folder) over the held-out paths; write ``after_run.json`` there."""
    from sb3_pgx.evaluate import EvaluationError, load_model

    run = json.loads((folder / grid.RUN_FILE).read_text())
    exp_dir = grid.experiment_dir(folder, run["algo"])
    if exp_dir is None:
        print(f"{folder}: no rl-zoo3 experiment folder", file=sys.stderr)
        return 1
    config = grid.read_zoo_yaml(exp_dir, "config.yml")
    if config.get("env_wrapper") or config.get("frame_stack"):
        # the evaluation drives the bare env: a model trained behind wrappers would be misjudged
        print(f"{folder}: trained with env_wrapper/frame_stack, which evaluate-run does not apply", file=sys.stderr)
        return 1
    model_path = exp_dir / f"{run['env']}.zip"
    model, _ = load_model(model_path)
    env_kwargs = {**run_env_kwargs(exp_dir), "warmup_episodes": 0}  # held-out paths, not goal-reaching warm-ups
    policy: Any = model
    if config.get("normalize"):
        try:  # (the final model's statistics, where rl-zoo3 saves them; not a checkpoint's)
            statistics = exp_dir / run["env"] / "vecnormalize.pkl"
            policy = NormalizedObservations(model, load_statistics(statistics, run["env"], env_kwargs))
        except EvaluationError as error:
            print(f"{folder}: {error}", file=sys.stderr)
            return 1
    seeds = list(range(first_seed, first_seed + n_paths))
    result = evaluation(lambda env: policy, run["env"], env_kwargs, seeds)
    (folder / AFTER_RUN_FILE).write_text(json.dumps(result))
    success = np.mean(result["per_path"]["success"])
    error = np.mean(result["per_path"]["mean_cross_track"])
    print(f"{folder.name}: {n_paths} paths, completed {success:.0%}, mean cross-track error {100 * error:.2f} cm")
    return 0


def load_statistics(path: Path, env_id: str, env_kwargs: dict[str, Any]) -> Any:
    """A run's VecNormalize statistics, frozen, checked against the env it is evaluated on."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from sb3_pgx.evaluate import load_vecnormalize

    venv = DummyVecEnv([lambda: gym.make(env_id, **env_kwargs)])
    try:
        return load_vecnormalize(path, venv, env_id)
    finally:
        venv.close()  # (normalising an observation does not need it)


class NormalizedObservations:
    """A model trained behind VecNormalize, driven on the bare env: each observation normalised with the run's
    statistics before ``predict`` (rewards are the env's own, as the metrics need)."""

    def __init__(self, model: Any, statistics: Any) -> None:
        self.model, self.statistics = model, statistics

    def predict(self, observation: np.ndarray, **kwargs: Any) -> tuple[np.ndarray, Any]:
        return self.model.predict(self.statistics.normalize_obs(observation), **kwargs)


CLASSICAL = {
    "pure pursuit": (CONTROL_ENV, PurePursuitController.for_env),
    "PID, tuned gains": (CONTROL_ENV, FeedbackLinearizedPIDController.for_env),
    "fixed tuned gains": (GAINS_ENV, FixedGainsPolicy.for_env),
}


def study_conditions(study: str, records: Path) -> list[dict[str, Any]]:
    """The distinct conditions of a study's run records, or of its hyperparameter files when none is recorded."""
    from study import expected_config, load_study

    found = {}
    runs = [json.loads(p.read_text()) for p in sorted((records / study).glob("*.json")) if p.name != "grid.json"]
    configs = [(run["env"], run.get("config") or {}) for run in runs]
    if not configs:
        loaded = load_study(study)
        configs = [(env, expected_config(v, env) or {}) for v in loaded.variants for env in loaded.variant_envs(v)]
    for env_id, config in configs:
        condition = condition_of(env_id, dict(config.get("env_kwargs") or {}))
        found[condition_name(condition)] = condition
    return [found[name] for name in sorted(found)]


def controllers(study: str, records: Path, n_paths: int, first_seed: int) -> int:
    seeds = list(range(first_seed, first_seed + n_paths))
    folder = records / study / CONTROLLERS
    folder.mkdir(parents=True, exist_ok=True)
    for condition in study_conditions(study, records):
        result = {}
        for name, (env_id, make) in CLASSICAL.items():
            result[name] = evaluation(make, env_id, {**condition, "observation": "rich"}, seeds)
            error = 100 * np.mean(result[name]["per_path"]["mean_cross_track"])
            print(f"{condition_name(condition)}, {name}: mean cross-track error {error:.2f} cm")
        (folder / f"{condition_name(condition)}.json").write_text(json.dumps({"condition": condition, "controllers": result}))
    return 0


#: the ``realistic`` preset's disturbances in groups of ``Disturbances`` fields
DISTURBANCE_GROUPS = {
    "pose noise": ("position_noise", "heading_noise"),
    "actuation lag": ("actuation_lag",),
    "bounded acceleration": ("max_acceleration",),
    "wheel-speed saturation": ("max_wheel_speed",),
    "under-steer": ("slip",),
    "parameter mismatch": ("parameter_mismatch",),
}


def disturbance_conditions() -> dict[str, dict[str, Any] | str | None]:
    """Condition name -> ``disturbances`` keyword: none, the realistic preset, the preset without each group (its
    fields at their defaults, which turn them off) and each group alone."""
    from dataclasses import asdict

    from sb3_pgx.envs.disturbances import PRESETS, Disturbances

    preset, defaults = asdict(PRESETS["realistic"]), asdict(Disturbances())
    off = {key: defaults[key] for group in DISTURBANCE_GROUPS.values() for key in group}
    conditions: dict[str, dict[str, Any] | str | None] = {"none": None, "the whole preset": "realistic"}
    conditions |= {
        f"the preset without {name}": {**preset, **{k: defaults[k] for k in group}}
        for name, group in DISTURBANCE_GROUPS.items()
    }
    conditions |= {
        f"{name} alone": {**preset, **off, **{k: preset[k] for k in group}} for name, group in DISTURBANCE_GROUPS.items()
    }
    return conditions


def disturbances(out: Path, n_paths: int, first_seed: int) -> int:
    seeds = list(range(first_seed, first_seed + n_paths))
    rows, nominal = [], None
    for name, value in disturbance_conditions().items():
        per_path = evaluation(FixedGainsPolicy.for_env, GAINS_ENV, {"disturbances": value, "observation": "rich"}, seeds)
        summary = seed_summary(per_path["per_path"])
        nominal = summary["mean_e"] if nominal is None else nominal
        vs_none = f"{summary['mean_e'] / nominal:.2f}x"
        cells = [cell([summary], metric) for metric in ("completed", "mean_e", "max_e", "effort")]
        rows.append("| " + " | ".join([name, *cells[:2], vs_none, *cells[2:]]) + " |")
        print(rows[-1], flush=True)
    lines = [
        "# path_following_disturbances: where the fixed gains' error under the realistic preset comes from",
        "",
        f"The fixed tuned gains (`FixedGainsPolicy` on `{GAINS_ENV}`, kinematic robot) on {n_paths} held-out paths"
        f" (reset seeds {first_seed}–{first_seed + n_paths - 1}) with no disturbance, with the `realistic` preset, with"
        " the preset less one of its disturbances, and with one disturbance alone at the preset's magnitude. Cross-track"
        " error e in cm; `vs none` divides the mean error by the undisturbed one. Command:"
        f" `python benchmarks/path_following.py disturbances --n-paths {n_paths} --first-seed {first_seed}`.",
        "",
        "| disturbances | completed | mean e (cm) | vs none | max e (cm) | effort |",
        "|---|---:|---:|---:|---:|---:|",
        *rows,
        "",
    ]
    out.mkdir(parents=True, exist_ok=True)
    (out / "path_following_disturbances.md").write_text("\n".join(lines))
    print(f"wrote {out / 'path_following_disturbances.md'}")
    return 0


# -- report ---------------------------------------------------------------------------------------------------------


def seed_summary(per_path: dict[str, list]) -> dict[str, float]:
    return {
        "completed": float(np.mean(per_path["success"])),
        "mean_e": float(np.mean(per_path["mean_cross_track"])),
        "max_e": float(np.max(per_path["max_cross_track"])),
        "effort": float(np.mean(per_path["mean_effort"])),
        "collisions": float(np.mean(per_path["collision"])),
    }


def fmt(values: list[float], scale: float = 1.0, digits: int = 2, unit: str = "") -> str:
    array = np.asarray(values) * scale
    text = f"{array.mean():.{digits}f}{unit}"
    return text + (f" ± {array.std():.{digits}f}" if len(array) > 1 else "")


#: how the tables show each metric of :func:`seed_summary`: (scale, digits, unit); errors in cm
METRIC_FORMATS = {
    "completed": (100, 0, "%"),
    "mean_e": (100, 2, ""),
    "max_e": (100, 1, ""),
    "effort": (1, 3, ""),
    "collisions": (100, 0, "%"),
}


def cell(summaries: list[dict[str, float]], metric: str) -> str:
    """A table cell: ``metric`` as mean ± std over ``summaries`` (one per training seed; one for a controller)."""
    return fmt([summary[metric] for summary in summaries], *METRIC_FORMATS[metric])


def report(name: str, records: Path, out: Path) -> int:
    runs = [json.loads(p.read_text()) for p in sorted((records / name).glob("*.json")) if p.name != "grid.json"]
    evaluated = [run for run in runs if run.get("after_run")]
    unevaluated = sorted(run["run_id"] for run in runs if not run.get("after_run"))
    controller_files = sorted((records / name / CONTROLLERS).glob("*.json"))
    if not evaluated and not controller_files:
        print(f"no evaluated runs or controllers in {records / name}", file=sys.stderr)
        return 1
    out.mkdir(parents=True, exist_ok=True)
    learned: dict[str, dict[tuple[str, str], list]] = defaultdict(lambda: defaultdict(list))
    for run in evaluated:
        condition = condition_name(condition_of(run["env"], run["after_run"]["env_kwargs"]))
        learned[condition][(run["algo"], run["env"])].append(run)
    classical = {}
    for path in controller_files:
        data = json.loads(path.read_text())
        classical[condition_name(data["condition"])] = data["controllers"]
    paths = {tuple(run["after_run"]["seeds"]) for run in evaluated}
    paths |= {tuple(c["seeds"]) for controls in classical.values() for c in controls.values()}
    path_text = ", ".join(f"{n} paths, reset seeds {first}–{first + n - 1}" for first, n in sorted(paths))
    lines = [
        f"# {name}: learned agents vs classical controllers on held-out paths",
        "",
        f"Every policy drives the same held-out paths ({path_text}; never a training reset), deterministic actions;"
        " learned agents: the final model of each training seed, mean ± std over seeds. Cross-track error e in cm:"
        " `mean e` averages each path's mean error; `max e` is the largest on any path (for learners, mean ± std over"
        " seeds of each seed's largest); effort is the mean (ω/ω_max)²; `vs fixed gains` and `vs best controller`"
        " divide the mean error by the fixed tuned gains' and by the lowest of the three controllers' in the same"
        " condition (< 1: the learner is better).",
        "",
    ]
    if len(paths) > 1:
        lines += ["**The policies were not all evaluated on the same paths**: compare within one set only.", ""]
    if unevaluated:
        lines += [f"Run records without a path evaluation (not counted): {', '.join(unevaluated)}.", ""]
    for condition in sorted(set(learned) | set(classical)):
        controls = classical.get(condition, {})
        control_e = {n: seed_summary(c["per_path"])["mean_e"] for n, c in controls.items()}
        best = min(control_e.values()) if control_e else None
        fixed = control_e.get("fixed tuned gains")
        lines += [
            f"## Condition `{condition}`",
            "",
            "| policy | env | seeds | completed | mean e (cm) | max e (cm) | effort | collisions | vs fixed gains |"
            " vs best controller |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for (label, env_id), variant_runs in sorted(learned.get(condition, {}).items()):
            summaries = [seed_summary(run["after_run"]["per_path"]) for run in variant_runs]
            lines.append(row(label, env_id, summaries, fixed, best, len(variant_runs)))
        for label, data in controls.items():
            lines.append(row(label, data["env"], [seed_summary(data["per_path"])], fixed, best, None))
        plot = f"{name}_paths_{condition}.png"
        if draw(out / plot, condition, learned.get(condition, {}), controls):
            lines += ["", f"![trajectories, condition {condition}]({plot})"]
        lines.append("")
    (out / f"{name}_paths.md").write_text("\n".join(lines))
    snippet = out / "snippets" / f"{name}_paths.md"
    snippet.parent.mkdir(exist_ok=True)
    snippet.write_text(headline(learned, classical) + "\n")
    print(f"wrote {out / f'{name}_paths.md'}")
    return 0


def headline(learned: dict[str, dict[tuple[str, str], list]], classical: dict[str, Any]) -> str:
    """One line per condition: the learner with the lowest mean error against the fixed gains and the best controller."""
    parts = []
    for condition in sorted(learned):
        controls = {n: seed_summary(c["per_path"])["mean_e"] for n, c in classical.get(condition, {}).items()}
        means = {
            key: [seed_summary(run["after_run"]["per_path"])["mean_e"] for run in runs]
            for key, runs in learned[condition].items()
        }
        (label, env), errors = min(means.items(), key=lambda item: float(np.mean(item[1])))
        text = f"`{condition}`: `{label}` on {env} {fmt(errors, 100)} cm ({len(errors)} seeds)"
        if "fixed tuned gains" in controls:
            fixed = controls["fixed tuned gains"]
            text += f", {np.mean(errors) / fixed:.2f}x the fixed tuned gains' {100 * fixed:.2f} cm"
        if controls:
            best_name, best = min(controls.items(), key=lambda item: item[1])
            text += f", {np.mean(errors) / best:.2f}x the best controller's ({best_name}, {100 * best:.2f} cm)"
        parts.append(text)
    return "; ".join(parts) if parts else "no evaluated runs yet"


def row(
    label: str, env: str, summaries: list[dict[str, float]], fixed: float | None, best: float | None, seeds: int | None
) -> str:
    """A table row: the metrics as mean ± std over ``summaries`` (one per training seed; one for a controller)."""
    mean_e = float(np.mean([s["mean_e"] for s in summaries]))
    cells = [
        label,
        env,
        str(seeds) if seeds is not None else "—",
        *(cell(summaries, metric) for metric in METRIC_FORMATS),
        f"{mean_e / fixed:.2f}x" if fixed else "—",
        f"{mean_e / best:.2f}x" if best else "—",
    ]
    return "| " + " | ".join(cells) + " |"


def draw(path: Path, condition: str, learned: dict[tuple[str, str], list], controls: dict[str, Any]) -> bool:
    """Trajectories on the first held-out path: each learned variant's lowest-seed run and each controller."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    traces = {
        f"{label} ({env_id})": min(runs, key=lambda r: r["seed"])["after_run"] for (label, env_id), runs in learned.items()
    }
    traces.update(controls)
    if not traces:
        return False
    first = next(iter(traces.values()))
    env = gym.make(first["env"], **first["env_kwargs"])
    env.reset(seed=first["seeds"][0])
    points = env.unwrapped.path.points
    env.close()
    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    ax.plot(points[:, 0], points[:, 1], color="0.8", lw=6, label="path", zorder=1)
    for label, data in traces.items():
        trajectory = np.asarray(data["drawn"][0])
        error = 100 * data["per_path"]["mean_cross_track"][0]
        ax.plot(trajectory[:, 0], trajectory[:, 1], lw=1.2, label=f"{label} ({error:.2f} cm)", zorder=2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"condition {condition}, path seed {first['seeds'][0]}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)
    return True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("evaluate-run", help="drive a finished run's model over the held-out paths")
    run.add_argument("run_folder", type=Path)
    control = commands.add_parser("controllers", help="the classical controllers on every condition of a study")
    control.add_argument("--study", required=True)
    control.add_argument("--records", type=Path, default=RECORDS)
    disturbed = commands.add_parser("disturbances", help="the fixed gains under the realistic preset, part by part")
    disturbed.add_argument("--out", type=Path, default=BENCHMARKS / "results")
    for sub in (run, control, disturbed):
        sub.add_argument("--n-paths", type=int, default=100)
        sub.add_argument("--first-seed", type=int, default=100_000)
    build = commands.add_parser("report", help="the report of a study's evaluated runs and controllers")
    build.add_argument("--name", required=True)
    build.add_argument("--records", type=Path, default=RECORDS)
    build.add_argument("--out", type=Path, default=BENCHMARKS / "results")
    args = parser.parse_args(argv)
    th.set_num_threads(1)
    if args.command == "evaluate-run":
        return evaluate_run(args.run_folder, args.n_paths, args.first_seed)
    if args.command == "controllers":
        return controllers(args.study, args.records, args.n_paths, args.first_seed)
    if args.command == "disturbances":
        return disturbances(args.out, args.n_paths, args.first_seed)
    return report(args.name, args.records, args.out)


if __name__ == "__main__":
    sys.exit(main())
