"""The auxiliary buffer B of PPG's Algorithm 1: (observation, value target) of the last N_pi rollouts."""

from __future__ import annotations

from collections.abc import Generator
from typing import NamedTuple

import numpy as np
import torch as th
from stable_baselines3.common.buffers import DictRolloutBuffer, RolloutBuffer
from stable_baselines3.common.type_aliases import TensorDict
from stable_baselines3.common.utils import obs_as_tensor

Observations = np.ndarray | dict[str, np.ndarray]


class AuxiliarySamples(NamedTuple):
    indices: np.ndarray
    observations: th.Tensor | TensorDict
    returns: th.Tensor


def _flat(rollout_buffer: RolloutBuffer, array: np.ndarray) -> np.ndarray:
    """``array`` as (n_steps * n_envs, ...), whether or not the buffer has flattened it already."""
    if not rollout_buffer.generator_ready:
        array = rollout_buffer.swap_and_flatten(array)
    return np.array(array, copy=True)


class AuxiliaryBuffer:
    """Stores (s_t, V_targ_t) for every step of the rollouts of one PPG phase.

    Observations keep their own dtype (images stay ``uint8``); value targets are the GAE returns
    computed at rollout time.

    :param device: where sampled minibatches are put
    """

    def __init__(self, device: th.device | str = "cpu"):
        self.device = th.device(device)
        self._observations: list[Observations] = []
        self._returns: list[np.ndarray] = []
        self.observations: Observations | None = None
        self.returns: np.ndarray | None = None

    def add(self, rollout_buffer: RolloutBuffer) -> None:
        """Append the observations and value targets of a (completed) rollout buffer."""
        if isinstance(rollout_buffer, DictRolloutBuffer):
            obs: Observations = {key: _flat(rollout_buffer, value) for key, value in rollout_buffer.observations.items()}
        else:
            obs = _flat(rollout_buffer, rollout_buffer.observations)
        self._observations.append(obs)
        self._returns.append(_flat(rollout_buffer, rollout_buffer.returns).reshape(-1))
        self.observations, self.returns = None, None

    @property
    def n_rollouts(self) -> int:
        return len(self._returns)

    def __len__(self) -> int:
        return sum(len(r) for r in self._returns)

    def _consolidate(self) -> None:
        if self.returns is None and self._returns:
            first = self._observations[0]
            if isinstance(first, dict):
                self.observations = {key: np.concatenate([o[key] for o in self._observations]) for key in first}  # type: ignore[index]
            else:
                self.observations = np.concatenate(self._observations)  # type: ignore[arg-type]
            self.returns = np.concatenate(self._returns)
            # keep a single consolidated copy
            self._observations, self._returns = [self.observations], [self.returns]

    def all_returns(self) -> np.ndarray:
        """Every stored value target, in storage order."""
        self._consolidate()
        return self.returns if self.returns is not None else np.zeros(0, dtype=np.float32)

    def reset(self) -> None:
        self._observations, self._returns = [], []
        self.observations, self.returns = None, None

    def _take(self, indices: np.ndarray) -> AuxiliarySamples:
        assert self.observations is not None and self.returns is not None
        if isinstance(self.observations, dict):
            obs: Observations = {key: value[indices] for key, value in self.observations.items()}
        else:
            obs = self.observations[indices]
        return AuxiliarySamples(
            indices=indices,
            observations=obs_as_tensor(obs, self.device),
            returns=th.as_tensor(self.returns[indices], device=self.device),
        )

    def get(self, batch_size: int, shuffle: bool = True) -> Generator[AuxiliarySamples, None, None]:
        """Yield minibatches that together visit every stored sample exactly once.

        :param batch_size: minibatch size (the last minibatch may be smaller)
        :param shuffle: visit the samples in a random order (``np.random``, seeded by SB3)
        """
        self._consolidate()
        n = len(self)
        order = np.random.permutation(n) if shuffle else np.arange(n)
        for start in range(0, n, batch_size):
            yield self._take(order[start : start + batch_size])
