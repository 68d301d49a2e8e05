"""Property-based tests (hypothesis) of the shared math (conjugate gradient, the KL of SB3's distributions, the
natural-gradient step size, the K-fold partition) and of the path-following environments, on drawn inputs."""

from __future__ import annotations

import math

import numpy as np
import torch as th
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from stable_baselines3.common.distributions import (
    CategoricalDistribution,
    DiagGaussianDistribution,
    MultiCategoricalDistribution,
)

from sb3_pgx.common.distributions import DistributionSnapshot, kl_divergence
from sb3_pgx.common.natural import conjugate_gradient, kl_step_size
from sb3_pgx.envs.disturbances import PRESETS as DISTURBANCE_PRESETS
from sb3_pgx.envs.kinematics import INTEGRATORS
from sb3_pgx.envs.path_following import ACTION_MODES, BASE_CONTROLLERS, OBSERVATIONS, ROBOTS
from sb3_pgx.kfold.folds import Segment, fold_index_grid, partition_folds, trajectories

EXAMPLES = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(min_value=0, max_value=2**31 - 1)


@EXAMPLES
@given(seed=seeds, dim=st.integers(1, 12), log_condition=st.floats(0.0, 4.0))
def test_conjugate_gradient_solves_random_spd_systems(seed: int, dim: int, log_condition: float) -> None:
    """With dim(b) iterations CG solves A x = b for SPD A (condition number up to 1e4) as a dense solve does."""
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.standard_normal((dim, dim)))
    eigenvalues = np.logspace(0.0, log_condition, dim)
    a = th.as_tensor(q @ np.diag(eigenvalues) @ q.T, dtype=th.float64)
    b = th.as_tensor(rng.standard_normal(dim), dtype=th.float64)
    result = conjugate_gradient(lambda v: a @ v, b, max_iter=4 * dim, residual_tol=1e-12)
    expected = th.linalg.solve(a, b)
    assert not result.breakdown
    assert th.allclose(result.solution, expected, rtol=1e-6, atol=1e-8 * float(expected.abs().max()))


@EXAMPLES
@given(seed=seeds, dim=st.integers(2, 8))
def test_conjugate_gradient_stops_at_negative_curvature(seed: int, dim: int) -> None:
    """A matrix with a negative eigenvalue along b: CG reports the breakdown and returns a finite iterate."""
    rng = np.random.default_rng(seed)
    b = th.as_tensor(rng.standard_normal(dim), dtype=th.float64)
    a = -th.eye(dim, dtype=th.float64)
    result = conjugate_gradient(lambda v: a @ v, b)
    assert result.breakdown and th.isfinite(result.solution).all()


def diag_gaussian(mean: np.ndarray, log_std: np.ndarray) -> DiagGaussianDistribution:
    dist = DiagGaussianDistribution(mean.shape[1])
    return dist.proba_distribution(th.as_tensor(mean), th.as_tensor(log_std))


@EXAMPLES
@given(seed=seeds, batch=st.integers(1, 6), dim=st.integers(1, 5), log_std_scale=st.floats(0.0, 9.0))
def test_gaussian_kl_matches_the_closed_form_for_extreme_standard_deviations(
    seed: int, batch: int, dim: int, log_std_scale: float
) -> None:
    """KL of two diagonal Gaussians, summed over action dimensions, with standard deviations from e^-9 to e^9."""
    rng = np.random.default_rng(seed)
    mean_old, mean_new = rng.standard_normal((2, batch, dim))
    log_std_old = rng.uniform(-log_std_scale, log_std_scale, dim)
    log_std_new = rng.uniform(-log_std_scale, log_std_scale, dim)
    kl = kl_divergence(diag_gaussian(mean_old, log_std_old), diag_gaussian(mean_new, log_std_new)).double()
    var_old, var_new = np.exp(2 * log_std_old), np.exp(2 * log_std_new)
    closed = 0.5 * ((var_old + (mean_old - mean_new) ** 2) / var_new - 1 + 2 * (log_std_new - log_std_old)).sum(axis=1)
    assert kl.shape == (batch,) and bool((kl >= -1e-6 * (1 + np.abs(closed).max())).all())
    np.testing.assert_allclose(kl.numpy(), closed, rtol=1e-5, atol=1e-6)


@EXAMPLES
@given(
    seed=seeds, batch=st.integers(1, 6), nvec=st.lists(st.integers(2, 6), min_size=1, max_size=3), scale=st.floats(0.0, 30.0)
)
def test_categorical_kl_matches_torch_and_is_additive_over_components(
    seed: int, batch: int, nvec: list[int], scale: float
) -> None:
    """The KL of a MultiDiscrete policy is the sum of its components' KLs, finite also for near-deterministic logits
    (logits up to ~100 apart, where float32 probabilities underflow and torch's own float32 formula gives inf)."""
    rng = np.random.default_rng(seed)
    old_logits = th.as_tensor(scale * rng.standard_normal((batch, sum(nvec))), dtype=th.float32)
    new_logits = th.as_tensor(scale * rng.standard_normal((batch, sum(nvec))), dtype=th.float32)
    old = MultiCategoricalDistribution(nvec).proba_distribution(old_logits)
    new = MultiCategoricalDistribution(nvec).proba_distribution(new_logits)
    kl = kl_divergence(DistributionSnapshot.of(old), new)
    # torch's KL in float64, where no probability underflows at these logits
    expected = sum(
        th.distributions.kl_divergence(
            th.distributions.Categorical(logits=o.double()), th.distributions.Categorical(logits=n.double())
        )
        for o, n in zip(th.split(old_logits, nvec, dim=1), th.split(new_logits, nvec, dim=1))
    )
    assert th.isfinite(kl).all() and th.allclose(kl.double(), expected, rtol=1e-4, atol=1e-4)
    same = kl_divergence(old, MultiCategoricalDistribution(nvec).proba_distribution(old_logits))
    assert th.allclose(same, th.zeros(batch), atol=1e-5)
    single = CategoricalDistribution(nvec[0]).proba_distribution(old_logits[:, : nvec[0]])
    assert kl_divergence(single, single).abs().max() < 1e-5


@EXAMPLES
@given(seed=seeds, batch=st.integers(1, 6), n=st.integers(1, 5), scale=st.floats(0.0, 30.0))
def test_bernoulli_kl_matches_torch_in_float64_and_stays_finite(seed: int, batch: int, n: int, scale: float) -> None:
    """MultiBinary policies: the KL summed over the n bits as torch's where that is finite, and finite everywhere."""
    from stable_baselines3.common.distributions import BernoulliDistribution

    rng = np.random.default_rng(seed)
    old_logits, new_logits = (th.as_tensor(scale * rng.standard_normal((batch, n)), dtype=th.float32) for _ in range(2))
    old = BernoulliDistribution(n).proba_distribution(old_logits)
    new = BernoulliDistribution(n).proba_distribution(new_logits)
    kl = kl_divergence(old, new)
    expected = th.distributions.kl_divergence(
        th.distributions.Bernoulli(logits=old_logits.double()), th.distributions.Bernoulli(logits=new_logits.double())
    ).sum(dim=1)
    assert kl.shape == (batch,) and th.isfinite(kl).all()
    finite = th.isfinite(expected)  # torch gives inf once sigmoid(logit) rounds to 1, even in float64
    assert th.allclose(kl.double()[finite], expected[finite], rtol=1e-4, atol=1e-4)


@EXAMPLES
@given(seed=seeds, dim=st.integers(1, 10), target_kl=st.floats(1e-5, 1.0))
def test_kl_step_size_puts_the_quadratic_kl_model_on_the_target(seed: int, dim: int, target_kl: float) -> None:
    """β = sqrt(2δ / sᵀFs): the step β·s has ½ (βs)ᵀF(βs) = δ."""
    rng = np.random.default_rng(seed)
    root = rng.standard_normal((dim, dim))
    fisher = th.as_tensor(root @ root.T + 0.1 * np.eye(dim), dtype=th.float64)
    direction = th.as_tensor(rng.standard_normal(dim), dtype=th.float64)
    beta = kl_step_size(direction, fisher @ direction, target_kl)
    step = beta * direction
    assert math.isclose(0.5 * float(step @ fisher @ step), target_kl, rel_tol=1e-6)


@st.composite
def rollouts(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    """A rollout's ``episode_starts`` (n_steps, n_envs) with random episode lengths, and ``last_episode_starts``."""
    n_steps, n_envs = draw(st.integers(2, 40)), draw(st.integers(1, 4))
    starts = np.zeros((n_steps, n_envs), dtype=bool)
    for env in range(n_envs):
        t = draw(st.integers(0, n_steps))
        while t < n_steps:
            starts[t, env] = True
            t += draw(st.integers(1, n_steps))
    last = np.array([draw(st.booleans()) for _ in range(n_envs)])
    return starts, last


@EXAMPLES
@given(rollout=rollouts(), n_folds=st.integers(1, 6), seed=seeds)
def test_fold_partitions_cover_every_step_once_and_are_reproducible(
    rollout: tuple[np.ndarray, np.ndarray], n_folds: int, seed: int
) -> None:
    """For random episode lengths: every step in exactly one fold, no empty fold, whole trajectories unless the
    fallback was needed, balanced within the longest trajectory, and the same folds for the same seed."""
    starts, last = rollout
    n_steps, n_envs = starts.shape
    segments = trajectories(starts, last)
    assert sum(segment.length for segment in segments) == n_steps * n_envs
    if n_steps * n_envs < n_folds:
        return
    folds, fallback = partition_folds(segments, n_folds, np.random.default_rng(seed))
    grid = fold_index_grid(folds, n_steps, n_envs)
    assert len(folds) == n_folds and all(folds) and (grid >= 0).all()
    assert sorted(np.unique(grid).tolist()) == list(range(n_folds))
    assert sum(segment.length for fold in folds for segment in fold) == n_steps * n_envs
    assert fallback == (len(segments) < n_folds)
    if not fallback:
        kept = {(s.env, s.start, s.end) for fold in folds for s in fold}
        assert kept == {(s.env, s.start, s.end) for s in segments}  # whole trajectories
        sizes = [sum(s.length for s in fold) for fold in folds]
        assert max(sizes) - min(sizes) <= max(s.length for s in segments)
    again, _ = partition_folds(segments, n_folds, np.random.default_rng(seed))
    assert [[(s.env, s.start, s.end) for s in fold] for fold in again] == [
        [(s.env, s.start, s.end) for s in fold] for fold in folds
    ]


def test_a_segment_counts_its_steps() -> None:
    assert Segment(env=0, start=3, end=7, terminal=True).length == 5


@st.composite
def path_following_keywords(draw: st.DrawFn) -> dict:
    """Keywords of the path-following envs drawn within their documented ranges."""
    robot = draw(st.sampled_from(ROBOTS))
    # the MuJoCo robot's time step is a whole number of its 5 ms physics steps
    dt = draw(st.integers(4, 60).map(lambda n: n * 0.005) if robot == "mujoco" else st.floats(0.02, 0.3))
    return {
        "max_speed": draw(st.floats(0.1, 2.0)),
        "max_turn_rate": draw(st.floats(0.2, 4.0)),
        "dt": dt,
        "integrator": draw(st.sampled_from(INTEGRATORS)),
        "path_length": draw(st.floats(1.0, 12.0)),
        "max_curvature": draw(st.floats(0.0, 2.0)),
        "n_curvature_modes": draw(st.integers(1, 5)),
        "lookahead": draw(st.floats(0.1, 2.0)),
        "observation": draw(st.sampled_from(OBSERVATIONS)),
        "n_lookahead": draw(st.integers(1, 5)),
        "max_deviation": draw(st.floats(0.3, 3.0)),
        "goal_radius": draw(st.floats(0.05, 0.5)),
        "start_position_noise": draw(st.floats(0.0, 0.2)),
        "start_heading_noise": draw(st.floats(0.0, 1.5)),
        "action_mode": draw(st.sampled_from(ACTION_MODES)),
        "base_controller": draw(st.sampled_from(BASE_CONTROLLERS)),
        "residual_scale": draw(st.floats(0.05, 1.0)),
        "reward": draw(st.sampled_from(["shaped", "vector_field"])),  # "tracking" is a cost of another scale
        "disturbances": draw(st.sampled_from([None, *DISTURBANCE_PRESETS])),
        "n_obstacles": draw(st.integers(0, 4)),
        "robot": robot,
    }


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(keywords=path_following_keywords(), pid=st.booleans(), seed=seeds, actions_seed=seeds)
def test_path_following_envs_give_finite_observations_bounded_rewards_and_reproducible_resets(
    keywords: dict, pid: bool, seed: int, actions_seed: int
) -> None:
    import gymnasium as gym

    import sb3_pgx.envs  # noqa: F401

    env_id = "PathFollowingPID-v0" if pid else "PathFollowing-v0"
    episodes = []
    for _ in range(2):
        env = gym.make(env_id, **keywords)
        env.action_space.seed(actions_seed)
        obs, _ = env.reset(seed=seed)
        observations, rewards = [obs], []
        for _ in range(60):
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            observations.append(obs)
            rewards.append(reward)
            if terminated or truncated:
                break
        episodes.append((np.stack(observations), np.array(rewards)))
        env.close()
    (obs_a, rewards_a), (obs_b, rewards_b) = episodes
    assert np.isfinite(obs_a).all() and np.isfinite(rewards_a).all()
    # each shaping term is normalised to its weight (direction 1, distance 0.5, turning 0.1), plus success 50 or
    # failure -10 on the last step
    assert np.abs(rewards_a).max() <= 1.0 + 0.5 + 0.1 + 50.0 + 1e-9
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rewards_a, rewards_b)
