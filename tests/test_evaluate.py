"""``python -m sb3_pgx evaluate``: class detection, agreement with evaluate_policy, clear errors."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import pytest
from gymnasium.envs.classic_control import CartPoleEnv
from sb3_contrib import QRDQN, TRPO
from stable_baselines3 import A2C, DQN, PPO, SAC, TD3
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_pgx.evaluate import detect_algorithm, evaluate, known_algorithms, saved_attributes
from tests.algos import ALGO_CASES

OURS = {"ppg", "npg", "vpg", "ppo_kl", "ppo_kfold", "trpo_kfold", "npg_kfold", "acktr"}


@pytest.mark.parametrize("name", sorted(OURS))
def test_evaluate_matches_evaluate_policy(name, tmp_path):
    algo_class, kwargs = ALGO_CASES[name]
    model = algo_class("MlpPolicy", "CartPole-v1", seed=0, **kwargs)
    model.learn(256)
    model.save(tmp_path / "model.zip")

    mean, _, length, _, detected = evaluate(tmp_path / "model.zip", "CartPole-v1", n_episodes=3, seed=5)
    assert detected == name

    env = gym.make("CartPole-v1")
    env.reset(seed=5)
    expected, _ = evaluate_policy(
        type(model).load(tmp_path / "model.zip"), DummyVecEnv([lambda: Monitor(env)]), n_eval_episodes=3
    )
    assert mean == pytest.approx(expected)
    assert length > 0


@pytest.mark.parametrize(
    ("key", "cls", "env_id"),
    [
        ("ppo", PPO, "CartPole-v1"),
        ("a2c", A2C, "CartPole-v1"),
        ("trpo", TRPO, "CartPole-v1"),
        ("dqn", DQN, "CartPole-v1"),
        ("qrdqn", QRDQN, "CartPole-v1"),
        ("sac", SAC, "Pendulum-v1"),
        ("td3", TD3, "Pendulum-v1"),
    ],
)
def test_detects_sb3_and_contrib_classes(key, cls, env_id, tmp_path):
    kwargs = {"buffer_size": 1000} if key in ("dqn", "qrdqn", "sac", "td3") else {}
    cls("MlpPolicy", env_id, **kwargs).save(tmp_path / "m.zip")
    assert detect_algorithm(*saved_attributes(tmp_path / "m.zip"), known_algorithms()) == key


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sb3_pgx", "evaluate", *args], capture_output=True, text=True, timeout=300)


def test_cli_prints_mean_and_fails_clearly(tmp_path):
    algo_class, kwargs = ALGO_CASES["ppg"]
    algo_class("MlpPolicy", "CartPole-v1", seed=0, **kwargs).save(tmp_path / "ppg.zip")
    ok = run_cli(str(tmp_path / "ppg.zip"), "--env", "CartPole-v1", "--n-episodes", "2")
    assert ok.returncode == 0, ok.stderr[-2000:]
    assert "(ppg)" in ok.stdout and "mean return" in ok.stdout

    missing = run_cli(str(tmp_path / "nope.zip"), "--env", "CartPole-v1")
    assert missing.returncode == 2 and "no model file" in missing.stderr

    (tmp_path / "corrupt.zip").write_bytes(b"not a zip at all")
    corrupt = run_cli(str(tmp_path / "corrupt.zip"), "--env", "CartPole-v1")
    assert corrupt.returncode == 2 and "not a Stable-Baselines3 model zip" in corrupt.stderr

    mismatch = run_cli(str(tmp_path / "ppg.zip"), "--env", "Pendulum-v1")
    assert mismatch.returncode == 2 and "cannot use" in mismatch.stderr
    assert "Traceback" not in missing.stderr + corrupt.stderr + mismatch.stderr


def test_render_shows_episodes_and_refuses_envs_that_cannot(tmp_path, monkeypatch):
    """--render runs the episodes in render_mode='human' (pygame's dummy video driver here)."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    algo_class, kwargs = ALGO_CASES["ppg"]
    algo_class("MlpPolicy", "CartPole-v1", seed=0, **kwargs).save(tmp_path / "ppg.zip")
    mean, _, length, _, _ = evaluate(tmp_path / "ppg.zip", "CartPole-v1", n_episodes=1, render=True)
    assert length >= 1 and mean == length  # CartPole pays 1 per step

    from sb3_pgx.evaluate import EvaluationError

    with pytest.raises(EvaluationError, match="choose one of --render"):
        evaluate(tmp_path / "ppg.zip", "CartPole-v1", render=True, video_folder=str(tmp_path))
    ok = run_cli(str(tmp_path / "ppg.zip"), "--env", "CartPole-v1", "--n-episodes", "1", "--render")
    assert ok.returncode == 0, ok.stderr[-2000:]

    class NoRenderCartPole(CartPoleEnv):
        metadata = {**CartPoleEnv.metadata, "render_modes": []}

    gym.register("NoRenderCartPole-v0", entry_point=NoRenderCartPole)
    try:
        with pytest.raises(EvaluationError, match="cannot render in mode 'human'"):
            evaluate(tmp_path / "ppg.zip", "NoRenderCartPole-v0", n_episodes=1, render=True)
    finally:
        del gym.envs.registry["NoRenderCartPole-v0"]
