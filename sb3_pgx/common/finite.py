"""A vectorised-env wrapper that stops (or warns) when an environment returns NaN or infinite observations or
rewards, naming the environment and the step, before the bad numbers reach the policy, a running mean or a buffer.

SB3's own ``VecCheckNan`` (which warns, or raises, and checks actions too) says whether the observations or the
rewards were bad, but not which environment, which sub-env or which step; this wrapper says all three. With
``on_nonfinite="warn"`` it warns and leaves the values as they are: sb3-pgx's algorithms then skip the updates they
spoil (their gradient guard), while SB3's own may stop with an error of their own. ``python -m sb3_pgx train`` puts
it under every environment it makes (``--check-finite error|warn|off``; default ``error``).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from sb3_pgx.common.checks import check_choice

CHECK_FINITE_MODES = ("error", "warn", "off")


class NonFiniteError(ValueError):
    """An environment returned a NaN or infinite observation or reward."""


def _bad_values(values: Any) -> np.ndarray | None:
    """Per sub-env, whether any float entry of ``values`` (an array or a dict of arrays) is NaN or infinite."""
    if isinstance(values, dict):
        parts = [_bad_values(part) for part in values.values()]
        found = [part for part in parts if part is not None]
        return np.logical_or.reduce(found) if found else None
    array = np.asarray(values)
    if not np.issubdtype(array.dtype, np.floating):
        return None  # integers and booleans are always finite
    return ~np.isfinite(array.reshape(len(array), -1)).all(axis=1)


class CheckFinite(VecEnvWrapper):
    """Raise :class:`NonFiniteError` (or warn) when observations or rewards are NaN or infinite.

    :param venv: the vectorised environment
    :param env_id: the environment's name for the messages (default: the id of its spec, if it has one)
    :param on_nonfinite: ``"error"`` raises, ``"warn"`` warns on the first bad value of each kind (observation or
        reward) and counts the rest in ``nonfinite_counts``, ``"off"`` only passes the values through
    """

    def __init__(self, venv: VecEnv, env_id: str | None = None, on_nonfinite: str = "error") -> None:
        super().__init__(venv)
        self.on_nonfinite = check_choice("on_nonfinite", on_nonfinite, CHECK_FINITE_MODES)
        self.env_id = env_id or self._spec_id()
        self.n_steps = 0  # vectorised steps since the wrapper was made
        self.episode_steps = np.zeros(self.num_envs, dtype=np.int64)
        self.nonfinite_counts = {"observation": 0, "reward": 0}

    def _spec_id(self) -> str:
        try:
            spec = self.venv.get_attr("spec", indices=[0])[0]
        except Exception:  # a VecEnv without attribute access
            return "the environment"
        return repr(spec.id) if spec is not None else "the environment"

    def reset(self) -> VecEnvObs:
        obs = self.venv.reset()
        self.episode_steps[:] = 0
        self._check("observation", obs, "after reset")
        return obs

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        self.n_steps += 1
        self.episode_steps += 1
        self._check("observation", obs, "")
        self._check("reward", rewards, "")
        self.episode_steps[dones] = 0
        return obs, rewards, dones, infos

    def _check(self, kind: str, values: Any, when: str) -> None:
        if self.on_nonfinite == "off":
            return
        bad = _bad_values(values)
        if bad is None or not bad.any():
            return
        index = int(np.flatnonzero(bad)[0])
        where = when or f"at step {self.n_steps} (step {self.episode_steps[index]} of sub-env {index}'s episode)"
        message = f"env {self.env_id} returned a non-finite {kind} {where}"
        first = self.nonfinite_counts[kind] == 0
        self.nonfinite_counts[kind] += int(bad.sum())
        if self.on_nonfinite == "error":
            raise NonFiniteError(message)
        if first:
            warnings.warn(f"{message}; later ones are counted, not reported", RuntimeWarning, stacklevel=2)
