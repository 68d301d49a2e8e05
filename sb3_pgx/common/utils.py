"""Small helpers shared by the algorithms: argument checks and batch manipulation."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.type_aliases import PyTorchObs


def check_int(name: str, value: Any, minimum: int) -> None:
    """Raise ``TypeError`` unless ``value`` is an int, ``ValueError`` unless it is >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")


def check_positive(name: str, value: Any, allow_none: bool = False, allow_zero: bool = False) -> None:
    """Raise ``ValueError`` unless a (non-schedule) number is > 0 (or >= 0 with ``allow_zero``)."""
    if value is None and allow_none:
        return
    if callable(value):  # schedules are checked when they are evaluated
        return
    if not isinstance(value, (int, float, np.number)) or isinstance(value, bool):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    ok = value >= 0 if allow_zero else value > 0
    if not ok:
        raise ValueError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value}")


def subsample(obs: PyTorchObs, step: int) -> PyTorchObs:
    """Every ``step``-th observation (dict observations: per key)."""
    if step == 1:
        return obs
    if isinstance(obs, dict):
        return {key: value[::step] for key, value in obs.items()}
    return obs[::step]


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
