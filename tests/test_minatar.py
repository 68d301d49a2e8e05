"""MinAtar support: the gymnasium ids, MinAtar's baseline network as a features extractor, and the bundled entries
that make `python -m sb3_pgx train --algo ppo|ppg --env MinAtar/Breakout-v1` work out of the box."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
import yaml
from torch import nn

import sb3_pgx.envs
from sb3_pgx import PPG
from sb3_pgx.common.torch_layers import MinAtarCNN


def test_importing_the_envs_registers_every_minatar_game() -> None:
    ids = sb3_pgx.envs.minatar_env_ids()
    assert len(ids) == 10 and all(env_id in gym.envs.registry for env_id in ids)
    env = gym.make("MinAtar/Breakout-v1")  # -v1: the minimal action set
    assert env.observation_space.shape == (10, 10, 4) and env.observation_space.dtype == np.bool_
    assert env.action_space.n == 3 and gym.make("MinAtar/Breakout-v0").action_space.n == 6
    env.close()
    # MinAtar's reset(seed) reseeds its game (gymnasium's checker objects that it does not also seed np_random, which
    # MinAtar does not use): a new env with the same seed and actions gives the same episode
    episodes = []
    for _ in range(2):
        env = gym.make("MinAtar/Breakout-v1")
        obs, _ = env.reset(seed=3)
        frames = [obs]
        for step in range(50):
            obs, _, terminated, truncated, _ = env.step(step % 3)
            frames.append(obs)
            if terminated or truncated:
                break
        episodes.append(np.stack(frames))
    assert np.array_equal(*episodes) and env.observation_space.contains(episodes[0][-1])
    env.close()


def test_minatar_cnn_is_the_baselines_network_on_channels_last_grids() -> None:
    space = gym.spaces.Box(0, 1, (10, 10, 4), dtype=bool)
    cnn = MinAtarCNN(space)
    convolutions = [m for m in cnn.modules() if isinstance(m, nn.Conv2d)]
    linears = [m for m in cnn.modules() if isinstance(m, nn.Linear)]
    assert [(c.in_channels, c.out_channels, c.kernel_size, c.stride) for c in convolutions] == [(4, 16, (3, 3), (1, 1))]
    assert [(lin.in_features, lin.out_features) for lin in linears] == [(16 * 8 * 8, 128)] and cnn.features_dim == 128
    grid = th.as_tensor(np.random.default_rng(0).random((5, 10, 10, 4)) < 0.2)
    features = cnn(grid)
    assert features.shape == (5, 128) and bool((features >= 0).all())
    # the same weights on the channels-first layout give the same features: the channels are moved, not mixed up
    first = MinAtarCNN(gym.spaces.Box(0, 1, (4, 10, 10), dtype=bool), channels_last=False)
    first.load_state_dict(cnn.state_dict())
    assert th.allclose(first(grid.permute(0, 3, 1, 2)), features)
    assert not th.allclose(cnn(grid.flip(-1)), features)  # the channels matter
    with pytest.raises(ValueError, match="observation_space: MinAtarCNN needs a 3-d Box"):
        MinAtarCNN(gym.spaces.Box(0, 1, (10, 40), dtype=bool))


def test_ppg_learns_steps_on_minatar_from_python_with_separate_networks() -> None:
    policy_kwargs = dict(features_extractor_class=MinAtarCNN, net_arch=[])
    model = PPG(
        "MlpPolicy", "MinAtar/Breakout-v1", n_steps=64, batch_size=64, n_policy_iterations=2, policy_kwargs=policy_kwargs
    )
    assert isinstance(model.policy.pi_features_extractor, MinAtarCNN)
    assert model.policy.pi_features_extractor is not model.policy.vf_features_extractor  # arch "dual"
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(256)
    assert any(not th.equal(b, p) for b, p in zip(before, model.policy.parameters()))


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "ppg"])
def test_command_line_trains_minatar_with_the_bundled_entry(algo: str, tmp_path) -> None:
    import subprocess
    import sys

    from stable_baselines3 import PPO

    command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", algo, "--env", "MinAtar/Breakout-v1", "-n", "1024"]
    result = subprocess.run([*command, "-f", str(tmp_path), "--seed", "0"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    [zip_file] = list(tmp_path.glob(f"{algo}/MinAtar-Breakout-v1_1/MinAtar-Breakout-v1.zip"))
    model = (PPG if algo == "ppg" else PPO).load(zip_file)
    extractor = model.policy.pi_features_extractor if algo == "ppg" else model.policy.features_extractor
    from sb3_pgx.zoo import bundled_hyperparams

    expected = yaml.safe_load(bundled_hyperparams(algo).read_text())["MinAtar/Breakout-v1"]
    assert isinstance(extractor, MinAtarCNN) and (model.n_envs, model.n_steps) == (expected["n_envs"], expected["n_steps"])


def test_command_line_names_the_extra_when_minatar_is_missing(monkeypatch) -> None:
    from sb3_pgx.cli import CommandLineError, check_train_arguments

    for env_id in sb3_pgx.envs.minatar_env_ids():  # as without the minatar package
        monkeypatch.delitem(gym.envs.registry, env_id)
    with pytest.raises(CommandLineError, match=r'need the minatar extra \(pip install -e "\.\[minatar\]" in a checkout\)'):
        check_train_arguments(["--algo", "ppg", "--env", "MinAtar/Breakout-v1"])
