"""Every example script runs end to end (tiny budgets)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(script: str, *args: str, cwd: Path) -> str:
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout


@pytest.mark.parametrize(
    "script",
    ["ppg_lunarlander.py", "ppg_planetary_lander_table5.py", "npg_linear_cartpole.py", "npg_hopper.py"],
)
def test_example_runs(script, tmp_path):
    assert "mean return" in run_example(script, "--timesteps", "2048", cwd=tmp_path)


def test_load_and_evaluate_example(tmp_path):
    run_example("ppg_lunarlander.py", "--timesteps", "2048", "--n-envs", "2", "--out", "m", cwd=tmp_path)
    assert "m.zip: mean return" in run_example("load_and_evaluate.py", "m.zip", "--episodes", "2", cwd=tmp_path)


def test_load_and_evaluate_example_loads_an_sb3_model(tmp_path):
    from stable_baselines3 import PPO

    PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32).save(tmp_path / "ppo")
    out = run_example(
        "load_and_evaluate.py", "ppo.zip", "--algo", "ppo", "--env", "CartPole-v1", "--episodes", "1", cwd=tmp_path
    )
    assert "ppo.zip: mean return" in out


def test_npg_hopper_example_saves_into_its_out_folder_only(tmp_path):
    run_example("npg_hopper.py", "--timesteps", "2048", "--out", "run", cwd=tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["model.zip", "vecnormalize.pkl"]


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_example_help_shows_every_default(script, tmp_path):
    """``--help`` of every example shows what each option defaults to."""
    result = subprocess.run([sys.executable, str(EXAMPLES / script), "--help"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    options = [line for line in result.stdout.splitlines() if line.strip().startswith("--") and "--help" not in line]
    assert options
    text = " ".join(result.stdout.split())
    assert text.count("(default:") >= len(options), result.stdout


def test_path_following_examples_and_benchmark_evaluation(tmp_path):
    """Train DDPG (tiny), compare it with the controllers, and run the 100-path benchmark script on it (2 paths)."""
    import json

    out = run_example("path_following_ddpg.py", "--timesteps", "300", "--eval-episodes", "2", "--out", "ddpg", cwd=tmp_path)
    assert "completion rate" in out
    png = tmp_path / "traj.png"
    out = run_example("path_following_evaluate.py", "ddpg.zip", "--episodes", "2", "--png", str(png), cwd=tmp_path)
    assert "pure pursuit" in out and "PID (hand-tuned)" in out and png.stat().st_size > 0

    # the benchmark's evaluation reads finished runs of the harness: lay one out by hand, evaluate it as the runner's
    # after-run step does, record it, add the controllers and build the report from the records
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        import records
    finally:
        sys.path.remove(str(REPO / "benchmarks"))
    run = tmp_path / "logs" / "pf" / "ddpg_PathFollowing-v0_s0"
    experiment = run / "ddpg" / "PathFollowing-v0_1"
    (experiment / "PathFollowing-v0").mkdir(parents=True)
    (tmp_path / "ddpg.zip").rename(experiment / "PathFollowing-v0.zip")
    (experiment / "PathFollowing-v0" / "config.yml").write_text("env_kwargs:\n  disturbances: realistic\n")
    started = {"algo": "ddpg", "env": "PathFollowing-v0", "seed": 0, "run_id": "ddpg_PathFollowing-v0_s0"}
    (run / "run.json").write_text(json.dumps(started))  # the runner calls the after-run step before done.json exists
    script = REPO / "benchmarks" / "path_following.py"

    def benchmark(*args):
        done = subprocess.run([sys.executable, str(script), *args], cwd=tmp_path, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-3000:]
        return done.stdout

    assert "2 paths, completed" in benchmark("evaluate-run", str(run), "--n-paths", "2")
    after = json.loads((run / "after_run.json").read_text())
    assert after["env_kwargs"] == {"disturbances": "realistic", "warmup_episodes": 0}  # held-out paths, no warm-up
    assert len(after["per_path"]["success"]) == 2
    done = {**started, "status": "done", "n_timesteps": 300, "experiment_dir": str(experiment)}
    (run / "done.json").write_text(json.dumps(done))
    record = records.build_record(run, "pf")
    assert record["after_run"] == after
    store = tmp_path / "records" / "pf"
    store.mkdir(parents=True)
    (store / "ddpg_PathFollowing-v0_s0.json").write_text(json.dumps(record))
    out = benchmark("controllers", "--study", "pf", "--records", str(tmp_path / "records"), "--n-paths", "2")
    assert "kinematic-realistic, fixed tuned gains" in out
    results = tmp_path / "results"
    benchmark("report", "--name", "pf", "--records", str(tmp_path / "records"), "--out", str(results))
    report = (results / "pf_paths.md").read_text()
    assert "## Condition `kinematic-realistic`" in report
    for name in ("| ddpg | PathFollowing-v0 | 1 |", "| pure pursuit |", "| PID, tuned gains |", "| fixed tuned gains |"):
        assert name in report, report
    fixed = next(line for line in report.splitlines() if line.startswith("| fixed tuned gains |"))
    assert " | 1.00x | " in fixed  # its own error over itself
    assert (results / "pf_paths_kinematic-realistic.png").stat().st_size > 0
    headline = (results / "snippets" / "pf_paths.md").read_text()
    assert headline.startswith("`kinematic-realistic`: `ddpg` on PathFollowing-v0 ") and "the fixed tuned gains'" in headline

    # a run trained behind VecNormalize is driven with its statistics; without them it is refused, with the reason
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    import sb3_pgx.envs  # noqa: F401  (registers the envs)

    (experiment / "PathFollowing-v0" / "config.yml").write_text("env_kwargs:\n  disturbances: realistic\nnormalize: true\n")
    refused = subprocess.run(
        [sys.executable, str(script), "evaluate-run", str(run), "--n-paths", "2"], capture_output=True, text=True, timeout=600
    )
    missing = f"no VecNormalize statistics file at {experiment / 'PathFollowing-v0' / 'vecnormalize.pkl'}"
    assert refused.returncode == 1 and missing in refused.stderr, refused.stderr[-2000:]
    statistics = VecNormalize(DummyVecEnv([lambda: gym.make("PathFollowing-v0", disturbances="realistic")]))
    statistics.obs_rms.mean[:] = 100.0  # far from any observation: every normalised one clipped to -10
    statistics.save(str(experiment / "PathFollowing-v0" / "vecnormalize.pkl"))
    statistics.close()
    assert "2 paths, completed" in benchmark("evaluate-run", str(run), "--n-paths", "2")
    normalized = json.loads((run / "after_run.json").read_text())
    assert normalized["per_path"]["mean_cross_track"] != after["per_path"]["mean_cross_track"]
