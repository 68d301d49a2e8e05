"""Small helpers shared by the algorithms: batch manipulation and logging (argument checks: ``checks.py``)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.type_aliases import PyTorchObs


def take_rows(obs: Any, index: Any) -> Any:
    """Rows ``index`` (a slice or an index array) of a batch of observations, tensor or array (dict: per key)."""
    if isinstance(obs, dict):
        return {key: value[index] for key, value in obs.items()}
    return obs[index]


def n_rows(obs: Any) -> int:
    """Batch size of a batch of observations (dict: of its first key)."""
    return len(next(iter(obs.values())) if isinstance(obs, dict) else obs)


def subsample(obs: PyTorchObs, step: int) -> PyTorchObs:
    """Every ``step``-th observation (dict observations: per key)."""
    return obs if step == 1 else take_rows(obs, slice(None, None, step))


def policy_actions(actions: th.Tensor, action_space: spaces.Space) -> th.Tensor:
    """Actions from a rollout buffer in the form SB3 distributions expect (long and flat for Discrete)."""
    if isinstance(action_space, spaces.Discrete):
        return actions.long().flatten()
    return actions


def normalized(advantages: th.Tensor, enabled: bool) -> th.Tensor:
    """Standardise advantages over the batch when ``enabled`` (and the batch has more than one sample)."""
    if enabled and len(advantages) > 1:
        return (advantages - advantages.mean()) / (advantages.std() + 1e-8)
    return advantages


def index_samples(samples: NamedTuple, index: th.Tensor) -> Any:
    """Rows ``index`` of every tensor field of a rollout-samples tuple (dict observations: per key)."""
    fields: list[Any] = [None if field is None else take_rows(field, index) for field in samples]
    return type(samples)(*fields)


def minibatches(samples: NamedTuple, batch_size: int) -> Iterator[tuple[th.Tensor, Any]]:
    """Shuffled minibatches (indices, samples) that visit every row of ``samples`` once (``np.random``)."""
    n = len(samples[1])  # actions
    order = th.as_tensor(np.random.permutation(n))
    for start in range(0, n, batch_size):
        index = order[start : start + batch_size]
        yield index, index_samples(samples, index)


def actor_critic_forward(policy: ActorCriticPolicy, obs: PyTorchObs) -> tuple[Distribution, th.Tensor, th.Tensor]:
    """One pass through an SB3 actor-critic policy: (action distribution, values (batch, 1), policy latent)."""
    features = policy.extract_features(obs)
    if policy.share_features_extractor:
        latent_pi, latent_vf = policy.mlp_extractor(features)
    else:
        pi_features, vf_features = features
        latent_pi = policy.mlp_extractor.forward_actor(pi_features)
        latent_vf = policy.mlp_extractor.forward_critic(vf_features)
    return policy._get_action_dist_from_latent(latent_pi), policy.value_net(latent_vf), latent_pi


def record_mean(logger: Any, key: str, values: list[float]) -> None:
    """Log the mean of ``values`` under ``key``; nothing when no value was collected (e.g. a phase that did not run)."""
    if values:
        logger.record(key, float(np.mean(values)))
