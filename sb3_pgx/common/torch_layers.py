"""Features extractors for SB3 policies."""

from __future__ import annotations

import gymnasium as gym
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class MinAtarCNN(BaseFeaturesExtractor):
    """The network of MinAtar's own baselines (Young and Tian 2019): one 3x3 convolution with 16 channels, stride 1,
    over the 10x10 grid, then a fully connected layer of ``features_dim`` (128) units, both with ReLU.

    For observations ``(height, width, channels)`` with channels last, as MinAtar gives them (``channels_last=True``,
    the default), or channels first. Use it from YAML as
    ``policy_kwargs: "dict(features_extractor_class=MinAtarCNN, net_arch=[])"`` (rl-zoo3 evaluates the string with
    this class in scope), so that the policy and value heads sit directly on the 128 features, as in the baselines.

    :param observation_space: a 3-d ``Box`` observation space
    :param features_dim: units of the fully connected layer (128 in MinAtar's baselines)
    :param channels: output channels of the convolution (16 in MinAtar's baselines)
    :param channels_last: whether the observation's last axis holds the channels
    """

    def __init__(
        self, observation_space: gym.spaces.Box, features_dim: int = 128, channels: int = 16, channels_last: bool = True
    ) -> None:
        if not isinstance(observation_space, gym.spaces.Box) or len(observation_space.shape) != 3:
            raise ValueError(
                f"observation_space: MinAtarCNN needs a 3-d Box (height, width, channels), got {observation_space}"
            )
        if features_dim < 1 or channels < 1:
            raise ValueError(f"features_dim and channels must be >= 1, got {features_dim} and {channels}")
        super().__init__(observation_space, features_dim)
        shape = observation_space.shape
        height, width, in_channels = shape if channels_last else (shape[1], shape[2], shape[0])
        self.channels_last = channels_last
        self.conv = nn.Sequential(nn.Conv2d(in_channels, channels, kernel_size=3, stride=1), nn.ReLU(), nn.Flatten())
        conv_out = channels * (height - 2) * (width - 2)
        self.linear = nn.Sequential(nn.Linear(conv_out, features_dim), nn.ReLU())

    def forward(self, observations: th.Tensor) -> th.Tensor:
        grid = observations.permute(0, 3, 1, 2) if self.channels_last else observations
        return self.linear(self.conv(grid.float()))
