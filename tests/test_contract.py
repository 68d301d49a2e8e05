"""The SB3 contract every sb3-pgx algorithm keeps (parametrized over ``tests/algos.py``)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from tests.algos import ALGO_CASES, BAD_CONFIGURATIONS, CLASS_NAMES, LEARNING_CHECKS, bad_configuration_kwargs, row_id
from tests.envs import ACTION_SPACES, ToyEnv

ALGOS = sorted(ALGO_CASES)


def make_model(name: str, env, seed: int = 0, **overrides):
    algo_class, kwargs = ALGO_CASES[name]
    return algo_class("MlpPolicy" if not _is_dict_env(env) else "MultiInputPolicy", env, seed=seed, **{**kwargs, **overrides})


def _is_dict_env(env) -> bool:
    from gymnasium import spaces

    return isinstance(env.observation_space, spaces.Dict)


def vec_env(action: str = "discrete", obs_kind: str = "vector", n_envs: int = 2, seed: int = 0):
    return make_vec_env(lambda: ToyEnv(ACTION_SPACES[action], obs_kind), n_envs=n_envs, seed=seed)


def flat_params(model) -> th.Tensor:
    return th.cat([p.detach().flatten() for p in model.policy.parameters()])


@pytest.mark.parametrize("name", ALGOS)
@pytest.mark.parametrize("action", sorted(ACTION_SPACES))
def test_every_action_space_learns_and_predicts(name, action):
    env = vec_env(action)
    model = make_model(name, env)
    before = flat_params(model).clone()
    model.learn(256)
    after = flat_params(model)
    assert th.isfinite(after).all()
    assert not th.equal(before, after), "training did not change the parameters"
    obs = env.reset()
    actions, _ = model.predict(obs, deterministic=True)
    assert actions.shape == (env.num_envs, *env.action_space.shape)
    assert all(env.action_space.contains(a) for a in actions)


@pytest.mark.parametrize("name", ALGOS)
@pytest.mark.parametrize("obs_kind", ["image", "dict"])
def test_image_and_dict_observations(name, obs_kind):
    env = vec_env("discrete", obs_kind)
    policy = "MultiInputPolicy" if obs_kind == "dict" else "CnnPolicy"
    algo_class, kwargs = ALGO_CASES[name]
    model = algo_class(policy, env, seed=0, **kwargs)
    before = flat_params(model).clone()
    model.learn(128)
    after = flat_params(model)
    assert th.isfinite(after).all()
    assert not th.equal(before, after), "training did not change the parameters"
    actions, _ = model.predict(env.reset(), deterministic=True)
    assert actions.shape == (env.num_envs,) and all(env.action_space.contains(a) for a in actions)


@pytest.mark.parametrize("name", ALGOS)
@pytest.mark.parametrize("action", ["discrete", "box"])
def test_save_load_predict_and_continue(name, action, tmp_path):
    env = vec_env(action)
    model = make_model(name, env)
    model.learn(256)
    path = tmp_path / "model.zip"
    model.save(path)

    loaded = type(model).load(path, env=env)
    obs = env.reset()
    for _ in range(3):
        a1, _ = model.predict(obs, deterministic=True)
        a2, _ = loaded.predict(obs, deterministic=True)
        np.testing.assert_allclose(a1, a2)
        obs, *_ = env.step(a1)
    for p1, p2 in zip(model.policy.state_dict().values(), loaded.policy.state_dict().values()):
        th.testing.assert_close(p1, p2)

    # learn continues after load, counting from the saved step count
    steps = loaded.num_timesteps
    before = flat_params(loaded).clone()
    loaded.learn(128, reset_num_timesteps=False)
    assert loaded.num_timesteps >= steps + 128
    assert not th.equal(before, flat_params(loaded))


@pytest.mark.parametrize("name", ALGOS)
def test_same_seed_same_parameters(name):
    params = []
    for _ in range(2):
        model = make_model(name, vec_env("box", seed=3), seed=3)
        model.learn(256)
        params.append(flat_params(model))
    th.testing.assert_close(params[0], params[1], rtol=0, atol=0)
    other = make_model(name, vec_env("box", seed=3), seed=4)
    other.learn(256)
    assert not th.equal(params[0], flat_params(other))


class CountingCallback(BaseCallback):
    def __init__(self):
        super().__init__()
        self.steps = 0
        self.rollouts = 0
        self.started = self.ended = False

    def _on_training_start(self) -> None:
        self.started = True

    def _on_rollout_end(self) -> None:
        self.rollouts += 1

    def _on_step(self) -> bool:
        self.steps += 1
        return True

    def _on_training_end(self) -> None:
        self.ended = True


@pytest.mark.parametrize("name", ALGOS)
def test_callbacks(name, tmp_path):
    env = vec_env("discrete")
    model = make_model(name, env)
    counter = CountingCallback()
    eval_env = vec_env("discrete", n_envs=1, seed=9)
    eval_cb = EvalCallback(
        eval_env, eval_freq=64, n_eval_episodes=2, log_path=str(tmp_path), best_model_save_path=str(tmp_path)
    )
    ckpt = CheckpointCallback(save_freq=64, save_path=str(tmp_path / "ckpt"), name_prefix="m")
    model.learn(256, callback=[counter, eval_cb, ckpt])
    assert counter.started and counter.ended
    assert counter.steps == model.num_timesteps // env.num_envs
    assert counter.rollouts == model.num_timesteps // (model.n_steps * env.num_envs)
    assert (tmp_path / "evaluations.npz").exists() and (tmp_path / "best_model.zip").exists()
    checkpoints = sorted((tmp_path / "ckpt").glob("m_*_steps.zip"))
    assert checkpoints
    type(model).load(checkpoints[-1])  # a checkpoint is a loadable model


class StopAfter(BaseCallback):
    def __init__(self, n_calls: int):
        super().__init__()
        self.limit = n_calls

    def _on_step(self) -> bool:
        return self.n_calls < self.limit


@pytest.mark.parametrize("name", ALGOS)
def test_callback_can_stop_training(name):
    model = make_model(name, vec_env("discrete"))
    model.learn(10_000, callback=StopAfter(10))
    assert model.num_timesteps == 10 * 2


@pytest.mark.parametrize("name", ALGOS)
def test_vecnormalize(name, tmp_path):
    env = VecNormalize(vec_env("box"), gamma=0.99)
    model = make_model(name, env)
    model.learn(256)
    assert env.obs_rms.count > 256
    model.save(tmp_path / "m.zip")
    env.save(str(tmp_path / "vecnormalize.pkl"))
    eval_env = VecNormalize.load(str(tmp_path / "vecnormalize.pkl"), DummyVecEnv([lambda: ToyEnv(ACTION_SPACES["box"])]))
    eval_env.training, eval_env.norm_reward = False, False
    loaded = type(model).load(tmp_path / "m.zip", env=eval_env)
    mean, _ = evaluate_policy(loaded, eval_env, n_eval_episodes=2)
    assert np.isfinite(mean)


@pytest.mark.parametrize("name", ALGOS)
def test_non_finite_data_skips_the_step_with_a_warning_and_leaves_the_weights_unchanged(name):
    model = make_model(name, vec_env("box"))
    model.learn(model.n_steps * model.n_envs)  # one rollout and update: the logger and the optimiser state exist
    # a fresh rollout, as learn collects before each train() (train() may reshape the buffer it reads)
    model.collect_rollouts(model.env, model._init_callback(None), model.rollout_buffer, n_rollout_steps=model.n_steps)
    buffer = model.rollout_buffer
    for field in ("rewards", "returns", "advantages"):
        getattr(buffer, field)[:] = np.nan
    modules = [model.policy]
    if getattr(model, "n_folds", 1) > 1:
        modules.append(model.fold_critics)
    before = [[p.detach().clone() for p in module.parameters()] for module in modules]
    with pytest.warns(UserWarning, match="non-finite"):
        model.train()
    for module, old_params in zip(modules, before):
        new_params = list(module.parameters())
        assert len(new_params) == len(old_params) > 0
        for old, new in zip(old_params, new_params):
            assert th.equal(old, new)


@pytest.mark.parametrize(
    ("name", "bad", "expected", "parameter"),
    BAD_CONFIGURATIONS,
    ids=[f"{name}-{row_id(bad)}" for name, bad, _, _ in BAD_CONFIGURATIONS],
)
def test_bad_configuration_raises(name, bad, expected, parameter):
    with pytest.raises(expected, match=parameter):
        CLASS_NAMES[name]("MlpPolicy", "CartPole-v1", **bad_configuration_kwargs(name, bad))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "algo_class", "env_id", "n_envs", "kwargs", "timesteps", "threshold"),
    LEARNING_CHECKS,
    ids=[row[0] for row in LEARNING_CHECKS],
)
def test_learns(name, algo_class, env_id, n_envs, kwargs, timesteps, threshold):
    env = make_vec_env(env_id, n_envs=n_envs, seed=kwargs["seed"])
    model = algo_class("MlpPolicy", env, **kwargs)
    model.learn(timesteps)
    mean_reward, _ = evaluate_policy(model, gym.make(env_id), n_eval_episodes=10)
    assert mean_reward >= threshold, mean_reward
    assert th.isfinite(flat_params(model)).all()
