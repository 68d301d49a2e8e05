"""Tiny test environments covering every observation and action space SB3's on-policy algorithms support."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

#: gymnasium's and SB3's env checkers only warn about much of what they find (an observation outside its space, a
#: NaN reward): with this mark each such warning fails the test
CHECKER_WARNINGS_FAIL = pytest.mark.filterwarnings("error::UserWarning")

ACTION_SPACES: dict[str, spaces.Space] = {
    "discrete": spaces.Discrete(3),
    "multidiscrete": spaces.MultiDiscrete([3, 2]),
    "multibinary": spaces.MultiBinary(3),
    "box": spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32),
}


class ToyEnv(gym.Env):
    """Short episodes; reward favours actions that match the sign pattern of the observation.

    :param action_space: any of ``ACTION_SPACES``
    :param obs_kind: ``"vector"``, ``"image"`` (uint8, channel-first) or ``"dict"`` (vector + image)
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, action_space: spaces.Space | None = None, obs_kind: str = "vector", episode_length: int = 20):
        self.action_space = action_space if action_space is not None else spaces.Discrete(2)
        vector = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        image = spaces.Box(0, 255, shape=(1, 36, 36), dtype=np.uint8)
        self.obs_kind = obs_kind
        if obs_kind == "vector":
            self.observation_space: spaces.Space = vector
        elif obs_kind == "image":
            self.observation_space = image
        elif obs_kind == "dict":
            self.observation_space = spaces.Dict({"vec": vector, "img": image})
        else:
            raise ValueError(obs_kind)
        self.episode_length = episode_length
        self._t = 0
        self._state = np.zeros(4, dtype=np.float32)

    def _obs(self) -> Any:
        image = np.full((1, 36, 36), int(127 + 120 * self._state[0]), dtype=np.uint8)
        if self.obs_kind == "vector":
            return self._state.copy()
        if self.obs_kind == "image":
            return image
        return {"vec": self._state.copy(), "img": image}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._t = 0
        self._state = self.np_random.uniform(-1, 1, size=4).astype(np.float32)
        return self._obs(), {}

    def step(self, action):
        target = float(self._state[0] > 0)
        flat = np.asarray(action, dtype=np.float64).reshape(-1)
        reward = -float(np.mean(np.abs(flat - target)))
        self._t += 1
        self._state = self.np_random.uniform(-1, 1, size=4).astype(np.float32)
        return self._obs(), reward, False, self._t >= self.episode_length, {}
