"""Environments that return NaN or infinite numbers: a clear error naming the env and the step, or a warning."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

from sb3_pgx.common.finite import CheckFinite, NonFiniteError, _bad_values

NAN_ENV = '''
import gymnasium as gym
import numpy as np


class Spoilt(gym.Wrapper):
    """CartPole whose {kind} turns {value} at step {step} of the first episode."""

    def __init__(self):
        super().__init__(gym.make("CartPole-v1"))
        self.steps = 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        if self.steps == {step}:
            if "{kind}" == "reward":
                reward = float("{value}")
            else:
                obs = np.full_like(obs, float("{value}"))
        return obs, reward, terminated, truncated, info


gym.register("Spoilt-v0", entry_point=Spoilt, max_episode_steps=500)
'''


class Spoilt(gym.Wrapper):
    def __init__(self, kind: str, value: float, step: int) -> None:
        super().__init__(gym.make("CartPole-v1"))
        self.kind, self.value, self.step_to_spoil, self.steps = kind, value, step, 0

    def step(self, action):
        obs, reward, _, _, info = self.env.step(action)
        self.steps += 1
        if self.steps == self.step_to_spoil:
            if self.kind == "reward":
                reward = self.value
            else:
                obs = np.full_like(obs, self.value)
        return obs, reward, False, False, info  # no episode ends before the spoilt step


def spoilt(kind: str, value: float, step: int = 5, n_envs: int = 2, env_id: str | None = "Spoilt-v0"):
    venv = make_vec_env(lambda: Spoilt(kind, value, step), n_envs=n_envs)
    return CheckFinite(venv, env_id=env_id)


@pytest.mark.parametrize(("kind", "value"), [("observation", np.nan), ("reward", np.inf), ("reward", -np.inf)])
def test_a_non_finite_value_stops_with_the_env_and_the_step(kind, value):
    env = spoilt(kind, value)
    env.reset()
    for _ in range(4):
        env.step(np.zeros(2, dtype=int))
    with pytest.raises(NonFiniteError, match=rf"env Spoilt-v0 returned a non-finite {kind} at step 5 \(step 5 of sub-env 0"):
        env.step(np.zeros(2, dtype=int))


def test_warn_mode_warns_once_per_kind_and_counts_and_off_is_silent(recwarn):
    env = CheckFinite(make_vec_env(lambda: Spoilt("reward", np.nan, 1), n_envs=2), on_nonfinite="warn")
    env.reset()
    with pytest.warns(RuntimeWarning, match=r"env 'CartPole-v1' returned a non-finite reward at step 1"):
        _, rewards, _, _ = env.step(np.zeros(2, dtype=int))
    assert np.isnan(rewards).all()  # passed through unchanged
    assert env.nonfinite_counts == {"observation": 0, "reward": 2}
    off = CheckFinite(make_vec_env(lambda: Spoilt("observation", np.nan, 1), n_envs=1), on_nonfinite="off")
    off.reset()
    recwarn.clear()
    obs, _, _, _ = off.step(np.zeros(1, dtype=int))
    assert np.isnan(obs).all() and off.nonfinite_counts["observation"] == 0
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
    with pytest.raises(ValueError, match="on_nonfinite must be one of"):
        CheckFinite(off.venv, on_nonfinite="ignore")


def test_a_nan_inside_a_dict_observation_is_found():
    from tests.envs import ToyEnv

    env = CheckFinite(make_vec_env(lambda: ToyEnv(obs_kind="dict"), n_envs=2), env_id="'Toy'")
    obs = env.reset()
    obs["vec"][1, 2] = np.nan
    with pytest.raises(NonFiniteError, match=r"env 'Toy' returned a non-finite observation at step 0 \(step 0 of sub-env 1"):
        env._check("observation", obs, "")


def test_finite_envs_pass_and_integer_or_dict_observations_are_checked_by_kind():
    from tests.envs import ToyEnv

    mixed = CheckFinite(make_vec_env(lambda: ToyEnv(obs_kind="dict"), n_envs=2), on_nonfinite="warn")
    mixed.reset()
    for _ in range(30):
        mixed.step(np.zeros(2, dtype=int))
    assert mixed.nonfinite_counts == {"observation": 0, "reward": 0}
    # a dict observation is bad in each sub-env where one of its float parts is; integer parts are never bad
    vector = np.array([[0.0, 1.0], [np.nan, 1.0]], dtype=np.float32)
    image = np.full((2, 3, 4, 4), 255, dtype=np.uint8)
    assert _bad_values({"vector": vector, "image": image}).tolist() == [False, True]
    speed = np.array([np.inf, 0.0])
    assert _bad_values({"vector": vector, "image": image, "speed": speed}).tolist() == [True, True]
    assert _bad_values(image) is None and _bad_values(np.array([[1], [2]])) is None
    checked = CheckFinite(make_vec_env("CartPole-v1", n_envs=2), on_nonfinite="warn")
    PPO("MlpPolicy", checked, n_steps=32, batch_size=32, n_epochs=1).learn(64)
    assert checked.nonfinite_counts == {"observation": 0, "reward": 0}


def test_command_line_stops_in_one_line_or_warns_and_goes_on(tmp_path: Path):
    (tmp_path / "spoilt_env.py").write_text(textwrap.dedent(NAN_ENV.format(kind="reward", value="nan", step=30)))
    # PPG: with warn, its gradient guard skips the update the NaN spoils (SB3's PPO has none, and stops)
    command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", "ppg", "--env", "Spoilt-v0", "--gym-packages"]
    command += ["spoilt_env", "-n", "256", "--conf-file", "spoilt.yml", "-f", "logs"]
    (tmp_path / "spoilt.yml").write_text("Spoilt-v0: {policy: MlpPolicy, n_steps: 64, batch_size: 64, aux_batch_size: 64}\n")
    stopped = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert stopped.returncode == 2, stopped.stderr[-3000:]
    last = stopped.stderr.strip().splitlines()[-1]
    expected = r"python -m sb3_pgx train: error: env 'Spoilt-v0' returned a non-finite reward at step 30 \(step \d+ of "
    assert re.fullmatch(expected + r"sub-env 0's episode\) \(--check-finite warn: warn and go on\)", last), last
    assert "Traceback" not in stopped.stderr
    warned = subprocess.run([*command, "--check-finite", "warn"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert warned.returncode == 0, warned.stderr[-3000:]
    assert "RuntimeWarning: env 'Spoilt-v0' returned a non-finite reward at step 30" in warned.stderr
    assert "non-finite loss; update skipped" in warned.stderr
