"""K-fold baselines: the partition, no leakage, K = 1 equivalence, both aggregation methods, save/load, learning."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from sb3_contrib import TRPO
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_pgx import NPG, KFoldNPG, KFoldPPO, KFoldTRPO
from sb3_pgx.common.kfold import KFoldMixin, partition_folds, trajectories
from sb3_pgx.common.natural import actor_parameters, flat_grad

PAIRS = [(KFoldPPO, PPO), (KFoldTRPO, TRPO), (KFoldNPG, NPG)]


def random_episode_starts(n_steps: int, n_envs: int, p: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    starts = (rng.random((n_steps, n_envs)) < p).astype(np.float32)
    return starts, (rng.random(n_envs) < p).astype(np.float32)


@pytest.mark.parametrize(("n_folds", "seed"), [(2, 0), (3, 1), (4, 2), (5, 3)])
def test_folds_hold_whole_trajectories_cover_everything_and_balance(n_folds, seed):
    starts, last = random_episode_starts(200, 3, 0.05, seed)
    segments = trajectories(starts, last)
    folds, fallback = partition_folds(segments, n_folds, np.random.default_rng(seed))
    assert not fallback
    # every fold holds whole trajectories, and the folds partition the trajectories
    assert sorted((s.env, s.start, s.end) for f in folds for s in f) == sorted((s.env, s.start, s.end) for s in segments)
    # every sample exactly once
    count = np.zeros((200, 3), dtype=int)
    for fold in folds:
        for s in fold:
            count[s.start : s.end + 1, s.env] += 1
    assert (count == 1).all()
    # balanced: greedy longest-first keeps every fold within one trajectory of the others
    sizes = [sum(s.length for s in f) for f in folds]
    assert max(sizes) - min(sizes) <= max(s.length for s in segments)
    # segments end exactly where episodes end (terminal) or at the rollout boundary
    for s in segments:
        assert s.terminal == bool(starts[s.end + 1, s.env] if s.end + 1 < 200 else last[s.env])
    # reproducible for a seed
    again, _ = partition_folds(segments, n_folds, np.random.default_rng(seed))
    assert again == folds


def test_fallback_to_contiguous_pieces():
    starts = np.zeros((100, 1), dtype=np.float32)  # one trajectory only
    segments = trajectories(starts, np.zeros(1))
    folds, fallback = partition_folds(segments, 4, np.random.default_rng(0))
    assert fallback and all(folds)
    covered = sorted(step for f in folds for s in f for step in range(s.start, s.end + 1))
    assert covered == list(range(100))
    assert sum(s.terminal for f in folds for s in f) == 0  # cuts are bootstrapped, never terminal


def cartpole(seed: int = 0):
    return make_vec_env("CartPole-v1", n_envs=2, seed=seed)


SMALL = dict(n_steps=128, batch_size=64, seed=3)


@pytest.mark.parametrize(("kfold_class", "base_class"), PAIRS)
def test_k1_equals_base_algorithm(kfold_class, base_class):
    base = base_class("MlpPolicy", cartpole(3), **SMALL)
    base.learn(3 * 256)
    kfold = kfold_class("MlpPolicy", cartpole(3), n_folds=1, **SMALL)
    kfold.learn(3 * 256)
    kfold_state = kfold.policy.state_dict()
    for key, value in base.policy.state_dict().items():
        th.testing.assert_close(kfold_state[key], value, rtol=0, atol=0, msg=key)


class RecordingKFold(KFoldNPG):
    def _critic_training_indices(self, fold, index):
        self.seen = getattr(self, "seen", {})
        self.seen.setdefault(fold, []).append(index)


def test_critic_k_never_sees_fold_k():
    model = RecordingKFold("MlpPolicy", cartpole(), n_folds=3, **SMALL)
    folds_seen = []
    original = KFoldMixin._fit_fold_critics

    def spy(self, fold_of, targets):
        folds_seen.append(fold_of.reshape(-1).copy())
        return original(self, fold_of, targets)

    RecordingKFold._fit_fold_critics = spy
    try:
        model.learn(2 * 256)
    finally:
        del RecordingKFold._fit_fold_critics
    assert len(folds_seen) == 2
    for iteration, fold_of in enumerate(folds_seen):
        for k in range(3):
            index = model.seen[k][iteration]
            assert not np.isin(index, np.flatnonzero(fold_of == k)).any()
            assert set(index) | set(np.flatnonzero(fold_of == k)) == set(range(fold_of.size))


def prepared(model_class, **kwargs):
    """A model with a filled rollout buffer and its fold partition, critics fitted and advantages computed."""
    model = model_class("MlpPolicy", cartpole(), n_folds=3, **{**SMALL, **kwargs})
    model.learn(256)  # one full iteration (warm-started critics), then a fresh rollout to work on
    model.rollout_buffer.reset()
    model.collect_rollouts(model.env, model._init_callback(None), model.rollout_buffer, model.n_steps)
    buffer = model.rollout_buffer
    folds, _ = partition_folds(trajectories(buffer.episode_starts, model._last_episode_starts), 3, np.random.default_rng(0))
    from sb3_pgx.common.kfold import fold_index_grid

    fold_of = fold_index_grid(folds, *buffer.rewards.shape)
    advantages = model._fold_advantages(folds)
    return model, advantages, fold_of


def test_method2_gradient_is_mean_of_fold_gradients():
    model, advantages, fold_of = prepared(KFoldNPG, n_critic_updates=0)
    normalised = model._normalised(advantages)
    sizes = np.bincount(fold_of.ravel(), minlength=3)
    weighted = normalised * fold_of.size / (3 * sizes[fold_of])
    # the rollout as flat (n_steps * n_envs) arrays, before the buffer flattens itself
    flat_obs = th.as_tensor(model._flat_observations())
    actions = th.as_tensor(model.rollout_buffer.actions.reshape(-1)).long()
    old_log_prob = th.as_tensor(model.rollout_buffer.log_probs.reshape(-1))
    model.rollout_buffer.advantages = weighted.astype(np.float32)
    data = next(model.rollout_buffer.get(batch_size=None))
    actor = actor_parameters(model.policy)
    model.normalize_advantage = False
    _, method2_gradient, _ = model.policy_gradient(data, actor)

    # independent: the mean over folds of ∇ mean_{i in fold k} r_i Â_i
    flat_adv = th.as_tensor(normalised.reshape(-1), dtype=th.float32)
    flat_fold = fold_of.reshape(-1)
    gradients = []
    for k in range(3):
        idx = th.as_tensor(np.flatnonzero(flat_fold == k))
        distribution = model.policy.get_distribution(flat_obs[idx])
        ratio = th.exp(distribution.log_prob(actions[idx]) - old_log_prob[idx])
        gradients.append(flat_grad((ratio * flat_adv[idx]).mean(), actor))
    th.testing.assert_close(method2_gradient, th.stack(gradients).mean(0), rtol=1e-4, atol=1e-6)


def test_method1_is_mean_of_independent_fold_updates():
    model, advantages, fold_of = prepared(KFoldNPG, n_critic_updates=0, fold_aggregation="parameters")
    start = copy.deepcopy(model)
    model._train_parameter_average(advantages, fold_of)
    normalised = start._normalised(advantages).astype(np.float32)
    results = []
    for k in range(3):
        worker = copy.deepcopy(start)
        worker.rollout_buffer = worker._fold_buffer(start.rollout_buffer, normalised, np.flatnonzero(fold_of.reshape(-1) == k))
        worker.normalize_advantage = False
        NPG.train(worker)
        results.append(worker.policy.state_dict())
    for key, value in model.policy.state_dict().items():
        th.testing.assert_close(value, th.stack([r[key] for r in results]).mean(0), msg=key)
    assert model._n_updates == worker._n_updates == start._n_updates + 1  # K fold updates count as one

    # the logged step lengths: KL(start ‖ policy) over the whole rollout, from the Categorical logits directly
    obs = th.as_tensor(start._flat_observations())

    def kl_from_start(state_dict):
        policy = copy.deepcopy(start.policy)
        policy.load_state_dict(state_dict)
        with th.no_grad():
            p = th.log_softmax(start.policy.get_distribution(obs).distribution.logits, -1)
            q = th.log_softmax(policy.get_distribution(obs).distribution.logits, -1)
        return float((p.exp() * (p - q)).sum(-1).mean())

    logged = model.logger.name_to_value
    assert logged["train/fold_step_kl"] == pytest.approx(np.mean([kl_from_start(r) for r in results]), rel=1e-4)
    assert logged["train/averaged_step_kl"] == pytest.approx(kl_from_start(model.policy.state_dict()), rel=1e-4)
    # small steps: logits near-linear in the parameters, and KL convex in the logits
    assert 0 < logged["train/averaged_step_kl"] < logged["train/fold_step_kl"]


def test_fold_buffer_holds_exactly_the_fold_samples():
    model, advantages, fold_of = prepared(KFoldPPO)
    index = np.flatnonzero(fold_of.reshape(-1) == 1)
    fold = model._fold_buffer(model.rollout_buffer, advantages.astype(np.float32), index)
    np.testing.assert_array_equal(fold.observations[:, 0], model._flat_observations()[index])
    np.testing.assert_array_equal(fold.advantages[:, 0], advantages.reshape(-1)[index].astype(np.float32))
    np.testing.assert_array_equal(fold.log_probs[:, 0], model.rollout_buffer.log_probs.reshape(-1)[index])


@pytest.mark.parametrize("kfold_class", [KFoldPPO, KFoldTRPO, KFoldNPG])
def test_save_load_keeps_fold_critics(kfold_class, tmp_path):
    model = kfold_class("MlpPolicy", cartpole(), n_folds=2, **SMALL)
    model.learn(256)
    model.save(tmp_path / "m.zip")
    loaded = kfold_class.load(tmp_path / "m.zip", env=cartpole())
    assert loaded.n_folds == 2
    for a, b in zip(model.fold_critics.state_dict().values(), loaded.fold_critics.state_dict().values()):
        th.testing.assert_close(a, b)
    saved = model.fold_critic_optimizer.state_dict()["state"]
    restored = loaded.fold_critic_optimizer.state_dict()["state"]
    assert saved.keys() == restored.keys() and saved
    loaded.learn(256, reset_num_timesteps=False)


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        (dict(n_folds=0), "n_folds"),
        (dict(fold_aggregation="median"), "fold_aggregation"),
        (dict(n_baseline_epochs=-1), "n_baseline_epochs"),
        (dict(baseline_learning_rate=0.0), "baseline_learning_rate"),
        (dict(baseline_net_arch=[32, 0]), "baseline_net_arch"),
        (dict(baseline_batch_size=0), "baseline_batch_size"),
    ],
)
@pytest.mark.parametrize("kfold_class", [KFoldPPO, KFoldTRPO, KFoldNPG])
def test_bad_configuration_raises(kfold_class, kwargs, parameter):
    with pytest.raises(ValueError, match=parameter):
        kfold_class("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32, **kwargs)


@pytest.mark.parametrize(
    ("kfold_class", "kwargs"),
    [
        (KFoldPPO, dict(n_steps=256, batch_size=64, n_epochs=10, learning_rate=1e-3)),
        (KFoldTRPO, dict(n_steps=512, batch_size=128)),
        (KFoldNPG, dict(n_steps=512, batch_size=128, target_kl=0.02)),
    ],
)
def test_learns_cartpole_with_two_folds(kfold_class, kwargs):
    env = make_vec_env("CartPole-v1", n_envs=4, seed=0)
    model = kfold_class("MlpPolicy", env, n_folds=2, seed=0, **kwargs)
    model.learn(60_000)
    mean_reward, _ = evaluate_policy(model, gym.make("CartPole-v1"), n_eval_episodes=10)
    assert mean_reward >= 300, mean_reward
