"""KL divergence between SB3 action distributions, and detached snapshots of them.

Every SB3 distribution wraps one or more ``torch.distributions`` objects:

=============================== ===================================================
SB3 distribution                torch parts
=============================== ===================================================
Categorical                     one ``Categorical`` (logits)
MultiCategorical                one ``Categorical`` per action dimension
Bernoulli                       one ``Bernoulli`` with shape (batch, n)
DiagGaussian                    one ``Normal`` with shape (batch, act_dim)
SquashedDiagGaussian            the ``Normal`` before the tanh
StateDependentNoise (gSDE)      the ``Normal`` of the (pre-squash) action
=============================== ===================================================

The KL used throughout sb3-pgx is the papers' quantity KL(old ‖ new) of the *joint* action
distribution, i.e. summed over action dimensions, with shape ``(batch,)``. tanh squashing is a
bijection, so the KL of a squashed Gaussian equals the KL of the Gaussian underneath.

For categorical and Bernoulli parts the KL is computed from log-probabilities: torch's own formula returns ``inf``
once a probability of the new distribution underflows to 0 in float32 (logits about 90 apart), although the KL is
finite (and large).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Union

import torch as th
from stable_baselines3.common.distributions import (
    BernoulliDistribution,
    CategoricalDistribution,
    DiagGaussianDistribution,
    Distribution,
    MultiCategoricalDistribution,
    StateDependentNoiseDistribution,
)
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.type_aliases import PyTorchObs
from torch.distributions import Bernoulli, Categorical, Normal
from torch.distributions import kl_divergence as torch_kl

from sb3_pgx.common.utils import n_rows, take_rows

TorchPart = Union[Categorical, Bernoulli, Normal]  # noqa: UP007 (runtime alias)


def _parts(dist: Distribution) -> list[TorchPart]:
    """The torch distributions an SB3 distribution is made of (see module docstring)."""
    if isinstance(dist, MultiCategoricalDistribution):
        return list(dist.distribution)
    if isinstance(
        dist,
        (CategoricalDistribution, BernoulliDistribution, DiagGaussianDistribution, StateDependentNoiseDistribution),
    ):
        # SquashedDiagGaussianDistribution subclasses DiagGaussianDistribution: .distribution is the pre-tanh Normal
        return [dist.distribution]
    raise TypeError(f"KL is not implemented for the distribution {type(dist).__name__}")


def _detach(part: TorchPart, index: th.Tensor | slice | None = None) -> TorchPart:
    """A copy of ``part`` with detached (and optionally indexed along the batch) parameters."""

    def take(tensor: th.Tensor) -> th.Tensor:
        tensor = tensor.detach()
        return tensor if index is None else tensor[index]

    if isinstance(part, Categorical):
        return Categorical(logits=take(part.logits), validate_args=False)
    if isinstance(part, Bernoulli):
        return Bernoulli(logits=take(part.logits), validate_args=False)
    if isinstance(part, Normal):
        return Normal(take(part.loc), take(part.scale), validate_args=False)
    raise TypeError(f"Unsupported torch distribution {type(part).__name__}")


def _cat(parts: Sequence[TorchPart]) -> TorchPart:
    """Concatenate same-kind torch distributions along the batch dimension."""
    first = parts[0]
    if isinstance(first, Categorical):
        return Categorical(logits=th.cat([p.logits for p in parts]), validate_args=False)  # type: ignore[union-attr]
    if isinstance(first, Bernoulli):
        return Bernoulli(logits=th.cat([p.logits for p in parts]), validate_args=False)  # type: ignore[union-attr]
    if isinstance(first, Normal):
        loc = th.cat([p.loc for p in parts])  # type: ignore[union-attr]
        scale = th.cat([p.scale for p in parts])  # type: ignore[union-attr]
        return Normal(loc, scale, validate_args=False)
    raise TypeError(f"Unsupported torch distribution {type(first).__name__}")


def _part_kl(old: TorchPart, new: TorchPart) -> th.Tensor:
    """KL(old ‖ new) of two torch parts of the same kind, elementwise over their batch and event dimensions."""
    if isinstance(old, Categorical) and isinstance(new, Categorical):
        # logits are normalised log-probabilities; p · (log p − log q) is finite wherever the logits are
        return (old.probs * (old.logits - new.logits)).sum(-1)
    if isinstance(old, Bernoulli) and isinstance(new, Bernoulli):
        log_p, log_not_p = -th.nn.functional.softplus(-old.logits), -th.nn.functional.softplus(old.logits)
        log_q, log_not_q = -th.nn.functional.softplus(-new.logits), -th.nn.functional.softplus(new.logits)
        return old.probs * (log_p - log_q) + (1 - old.probs) * (log_not_p - log_not_q)
    return torch_kl(old, new)


def _sum_to_batch(kl: th.Tensor) -> th.Tensor:
    """Sum a per-dimension KL over every axis but the batch axis."""
    return kl.reshape(kl.shape[0], -1).sum(dim=1) if kl.dim() > 1 else kl


class DistributionSnapshot:
    """Frozen copy of an SB3 action distribution over a batch of states.

    The snapshot holds detached parameter tensors, so it stays valid when the policy that
    produced it is later updated; it can be indexed by a batch of sample indices (for
    minibatches) and concatenated (to cover a buffer computed in chunks).

    :param parts: detached torch distributions (see :func:`DistributionSnapshot.of`)
    """

    def __init__(self, parts: Sequence[TorchPart]):
        self.parts = list(parts)

    @classmethod
    def of(cls, dist: Distribution | DistributionSnapshot) -> DistributionSnapshot:
        """Snapshot an SB3 distribution (or copy a snapshot)."""
        parts = dist.parts if isinstance(dist, DistributionSnapshot) else _parts(dist)
        return cls([_detach(part) for part in parts])

    @classmethod
    def cat(cls, snapshots: Sequence[DistributionSnapshot]) -> DistributionSnapshot:
        """Concatenate snapshots of the same distribution type along the batch."""
        if not snapshots:
            raise ValueError("cannot concatenate an empty list of snapshots")
        return cls([_cat(parts) for parts in zip(*(s.parts for s in snapshots))])

    def __getitem__(self, index: th.Tensor | slice) -> DistributionSnapshot:
        return DistributionSnapshot([_detach(part, index) for part in self.parts])

    def __len__(self) -> int:
        part = self.parts[0]
        return int((part.logits if isinstance(part, (Categorical, Bernoulli)) else part.loc).shape[0])


def kl_divergence(old: Distribution | DistributionSnapshot, new: Distribution | DistributionSnapshot) -> th.Tensor:
    """KL(old ‖ new) summed over action dimensions, shape ``(batch,)``.

    Gradients flow through whichever argument is a live SB3 distribution; snapshots are constants.

    :param old: the reference distribution (usually a :class:`DistributionSnapshot` of the old policy)
    :param new: the distribution being optimised
    :return: per-state KL divergence
    """
    old_parts = old.parts if isinstance(old, DistributionSnapshot) else _parts(old)
    new_parts = new.parts if isinstance(new, DistributionSnapshot) else _parts(new)
    if len(old_parts) != len(new_parts):
        raise ValueError("old and new distributions have a different number of action components")
    total = None
    for old_part, new_part in zip(old_parts, new_parts):
        kl = _sum_to_batch(_part_kl(old_part, new_part))
        total = kl if total is None else total + kl
    assert total is not None
    return total


@th.no_grad()
def policy_snapshot(policy: ActorCriticPolicy, obs: PyTorchObs, chunk: int = 4096) -> DistributionSnapshot:
    """The policy's action distribution at every state of ``obs``, computed in chunks and frozen.

    :param policy: an SB3 policy with ``get_distribution``
    :param obs: a batch of observations (tensor, or dict of tensors with the same batch size)
    :param chunk: states per forward pass (bounds memory on large rollouts)
    """
    n = n_rows(obs)
    return DistributionSnapshot.cat(
        [DistributionSnapshot.of(policy.get_distribution(take_rows(obs, slice(i, i + chunk)))) for i in range(0, n, chunk)]
    )


@th.no_grad()
def mean_policy_kl(policy: ActorCriticPolicy, obs: PyTorchObs, old: DistributionSnapshot, chunk: int = 4096) -> float:
    """Mean over the states of ``obs`` of KL(old ‖ policy), ``old`` a :func:`policy_snapshot` of the same states."""
    n = n_rows(obs)
    total = 0.0
    for i in range(0, n, chunk):
        new = policy.get_distribution(take_rows(obs, slice(i, i + chunk)))
        total += kl_divergence(old[slice(i, i + chunk)], new).sum().item()
    return total / n
