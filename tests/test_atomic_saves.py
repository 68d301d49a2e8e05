"""A process killed while it saves leaves the previous model zip or VecNormalize file intact (atomic saves)."""

from __future__ import annotations

import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

SAVER = textwrap.dedent(
    """
    import sys
    import gymnasium as gym
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    if sys.argv[2] == "atomic":
        from sb3_pgx.common.atomic import install_atomic_saves
        install_atomic_saves()
    env = VecNormalize(DummyVecEnv([lambda: gym.make("CartPole-v1")]))
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=32, policy_kwargs=dict(net_arch=[256, 256]))
    folder = sys.argv[1]
    print("ready", flush=True)
    while True:  # save over the same files as fast as possible, until killed
        model.save(f"{folder}/model")
        env.save(f"{folder}/vecnormalize.pkl")
    """
)


def kill_while_saving(folder: Path, mode: str, kills: int, seed: int) -> tuple[int, int]:
    """Start a process that saves in a loop, SIGKILL it at a random moment, ``kills`` times; after each kill try
    loading what is on disk. Returns (kills that left a file behind, files that did not load)."""
    rng = random.Random(seed)
    checked = broken = 0
    for _ in range(kills):
        saver = subprocess.Popen([sys.executable, "-c", SAVER, str(folder), mode], stdout=subprocess.PIPE, text=True)
        assert saver.stdout is not None and saver.stdout.readline().strip() == "ready"
        time.sleep(rng.uniform(0.05, 0.6))
        saver.send_signal(signal.SIGKILL)
        saver.wait()
        if not (folder / "model.zip").exists():
            continue
        checked += 1
        env = DummyVecEnv([lambda: __import__("gymnasium").make("CartPole-v1")])
        try:
            PPO.load(folder / "model.zip", device="cpu")
            VecNormalize.load(str(folder / "vecnormalize.pkl"), env)
        except Exception:  # any failure to load is a corrupt file
            broken += 1
    return checked, broken


@pytest.mark.slow
def test_saves_killed_at_random_moments_leave_files_that_load(tmp_path: Path) -> None:
    checked, broken = kill_while_saving(tmp_path, "atomic", kills=12, seed=0)
    assert checked >= 9 and broken == 0, (checked, broken)
    # the control: the same kills during SB3's own saves do leave files that do not load (11 of 12 when measured)
    (tmp_path / "plain").mkdir()
    checked, broken = kill_while_saving(tmp_path / "plain", "plain", kills=6, seed=0)
    assert broken > 0, (checked, broken)


def test_an_atomic_save_replaces_the_file_only_when_complete(tmp_path: Path) -> None:
    from sb3_pgx.common.atomic import install_atomic_saves, replacing

    install_atomic_saves()
    model = PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32)
    model.save(tmp_path / "model")  # SB3 adds .zip to a path without a suffix; so does the atomic save
    assert (tmp_path / "model.zip").is_file() and PPO.load(tmp_path / "model.zip").n_steps == 64
    before = (tmp_path / "model.zip").read_bytes()
    with pytest.raises(RuntimeError), replacing(tmp_path / "model.zip") as temporary:
        temporary.write_bytes(b"half a zip")
        raise RuntimeError("killed")
    assert (tmp_path / "model.zip").read_bytes() == before and not list(tmp_path.glob(".model.*"))


def test_a_replay_buffer_is_saved_atomically(tmp_path: Path) -> None:
    """An off-policy model's replay buffer goes through the atomic save too, with SB3's added suffix."""
    from stable_baselines3 import DQN
    from stable_baselines3.common import off_policy_algorithm
    from stable_baselines3.common.save_util import load_from_pkl

    from sb3_pgx.common.atomic import install_atomic_saves

    install_atomic_saves()
    assert hasattr(off_policy_algorithm.save_to_pkl, "__wrapped__")  # the atomic version is the one SB3 calls
    model = DQN("MlpPolicy", "CartPole-v1", buffer_size=500, learning_starts=10).learn(100)
    model.save_replay_buffer(tmp_path / "buffer")
    assert load_from_pkl(tmp_path / "buffer.pkl").size() == 100 and not list(tmp_path.glob(".buffer.*"))
    before = (tmp_path / "buffer.pkl").read_bytes()

    class Unpicklable:
        def __reduce__(self):
            raise RuntimeError("killed halfway")

    model.replay_buffer.observations = [model.replay_buffer.observations, Unpicklable()]  # pickling fails midway
    with pytest.raises(RuntimeError, match="killed halfway"):
        model.save_replay_buffer(tmp_path / "buffer.pkl")
    assert (tmp_path / "buffer.pkl").read_bytes() == before and not list(tmp_path.glob(".buffer.*"))
