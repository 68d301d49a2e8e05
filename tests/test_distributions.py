"""The shared KL (sb3_pgx.common.distributions) against closed forms, for every SB3 distribution."""

from __future__ import annotations

import math

import pytest
import torch as th
from stable_baselines3.common.distributions import (
    BernoulliDistribution,
    CategoricalDistribution,
    DiagGaussianDistribution,
    MultiCategoricalDistribution,
    SquashedDiagGaussianDistribution,
    StateDependentNoiseDistribution,
)

from sb3_pgx.common.distributions import DistributionSnapshot, kl_divergence

BATCH = 7


def categorical(logits):
    return CategoricalDistribution(logits.shape[-1]).proba_distribution(logits)


def gaussian(mean, log_std, cls=DiagGaussianDistribution):
    return cls(mean.shape[-1]).proba_distribution(mean, log_std)


def test_categorical_closed_form():
    g = th.Generator().manual_seed(0)
    p_logits, q_logits = th.randn(BATCH, 4, generator=g), th.randn(BATCH, 4, generator=g)
    kl = kl_divergence(categorical(p_logits), categorical(q_logits))
    p, q = p_logits.softmax(-1), q_logits.softmax(-1)
    expected = (p * (p.log() - q.log())).sum(-1)
    assert kl.shape == (BATCH,)
    th.testing.assert_close(kl, expected)


@pytest.mark.parametrize("cls", [DiagGaussianDistribution, SquashedDiagGaussianDistribution])
def test_diag_gaussian_closed_form_summed_over_dims(cls):
    g = th.Generator().manual_seed(1)
    m1, m2 = th.randn(BATCH, 3, generator=g), th.randn(BATCH, 3, generator=g)
    s1, s2 = th.randn(3, generator=g) * 0.3, th.randn(3, generator=g) * 0.3
    kl = kl_divergence(gaussian(m1, s1, cls), gaussian(m2, s2, cls))
    var1, var2 = th.exp(2 * s1), th.exp(2 * s2)
    expected = (s2 - s1 + (var1 + (m1 - m2) ** 2) / (2 * var2) - 0.5).sum(-1)
    assert kl.shape == (BATCH,)
    th.testing.assert_close(kl, expected)


def test_multicategorical_is_sum_of_parts():
    g = th.Generator().manual_seed(2)
    dims = [3, 2, 4]
    a, b = th.randn(BATCH, sum(dims), generator=g), th.randn(BATCH, sum(dims), generator=g)
    kl = kl_divergence(
        MultiCategoricalDistribution(dims).proba_distribution(a), MultiCategoricalDistribution(dims).proba_distribution(b)
    )
    expected = sum(kl_divergence(categorical(x), categorical(y)) for x, y in zip(th.split(a, dims, 1), th.split(b, dims, 1)))
    th.testing.assert_close(kl, expected)


def test_bernoulli_closed_form():
    g = th.Generator().manual_seed(3)
    a, b = th.randn(BATCH, 5, generator=g), th.randn(BATCH, 5, generator=g)
    kl = kl_divergence(BernoulliDistribution(5).proba_distribution(a), BernoulliDistribution(5).proba_distribution(b))
    p, q = th.sigmoid(a), th.sigmoid(b)
    expected = (p * (p / q).log() + (1 - p) * ((1 - p) / (1 - q)).log()).sum(-1)
    th.testing.assert_close(kl, expected)


def test_state_dependent_noise():
    g = th.Generator().manual_seed(4)
    dist = StateDependentNoiseDistribution(2)
    latent = th.randn(BATCH, 6, generator=g)
    log_std = th.randn(6, 2, generator=g) * 0.2
    d1 = dist.proba_distribution(th.randn(BATCH, 2, generator=g), log_std, latent)
    d1_snap = DistributionSnapshot.of(d1)
    d2 = StateDependentNoiseDistribution(2).proba_distribution(th.randn(BATCH, 2, generator=g), log_std + 0.1, latent)
    kl = kl_divergence(d1_snap, d2)
    m1, s1 = d1.distribution.loc, d1.distribution.scale  # SB3's own distribution, not the snapshot under test
    m2, s2 = d2.distribution.loc, d2.distribution.scale
    expected = (th.log(s2 / s1) + (s1**2 + (m1 - m2) ** 2) / (2 * s2**2) - 0.5).sum(-1)
    assert kl.shape == (BATCH,)
    th.testing.assert_close(kl, expected)


@pytest.mark.parametrize("kind", ["categorical", "gaussian"])
def test_identical_distributions_have_zero_kl(kind):
    x = th.randn(BATCH, 3)
    dist = categorical(x) if kind == "categorical" else gaussian(x, th.zeros(3))
    th.testing.assert_close(kl_divergence(dist, dist), th.zeros(BATCH))
    th.testing.assert_close(kl_divergence(DistributionSnapshot.of(dist), dist), th.zeros(BATCH))


def test_snapshot_survives_parameter_change_and_indexes():
    net = th.nn.Linear(2, 3)
    obs = th.randn(BATCH, 2)
    snapshot = DistributionSnapshot.of(categorical(net(obs)))
    frozen_logits = snapshot.parts[0].logits.clone()
    with th.no_grad():
        net.weight.add_(th.randn(3, 2, generator=th.Generator().manual_seed(5)))
    th.testing.assert_close(snapshot.parts[0].logits, frozen_logits)
    new = categorical(net(obs))
    kl = kl_divergence(snapshot, new)
    assert (kl > 0).all()
    # gradients flow into the new distribution only
    kl.mean().backward()
    assert net.weight.grad is not None and net.weight.grad.abs().sum() > 0
    # indexing and concatenation preserve per-sample values
    idx = th.tensor([4, 0, 2])
    th.testing.assert_close(kl_divergence(snapshot[idx], categorical(net(obs[idx]))), kl[idx].detach())
    both = DistributionSnapshot.cat([snapshot[:3], snapshot[3:]])
    assert len(both) == BATCH
    th.testing.assert_close(both.parts[0].logits, frozen_logits)


def test_kl_of_known_gaussians():
    # N(0, 1) vs N(1, 1) in each of 2 dims: 0.5 per dim
    d1 = gaussian(th.zeros(1, 2), th.zeros(2))
    d2 = gaussian(th.ones(1, 2), th.zeros(2))
    assert kl_divergence(d1, d2).item() == pytest.approx(1.0)
    # N(0, 1) vs N(0, e^2): log(e) + 1/(2 e^2) - 1/2 per dim
    d3 = gaussian(th.zeros(1, 1), th.ones(1))
    assert kl_divergence(gaussian(th.zeros(1, 1), th.zeros(1)), d3).item() == pytest.approx(1 + 1 / (2 * math.e**2) - 0.5)
