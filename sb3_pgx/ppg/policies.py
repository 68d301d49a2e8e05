"""Actor-critic policies for PPG: SB3's ``ActorCriticPolicy`` plus an auxiliary value head.

The auxiliary value head sits on the *policy* network's latent features; during PPG's
auxiliary phase it is trained to predict the value targets, which distils value information
into the policy's representation (Cobbe et al. 2020, section 3).

Architectures (``arch``):

* ``"dual"`` (default): separate policy and value networks (``share_features_extractor=False``).
* ``"shared"``: one features extractor for both; the value loss also trains the shared features
  (this is SB3 PPO's own default layout).
* ``"detach"``: one features extractor for both, but the value stream sees the features through
  ``detach()``, so only policy-side losses (clipped surrogate, auxiliary value, clone KL) shape them.
"""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import CombinedExtractor, MlpExtractor, NatureCNN
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_pgx.common.utils import actor_critic_forward

ARCHITECTURES = ("dual", "shared", "detach")


class DetachedCriticMlpExtractor(MlpExtractor):
    """``MlpExtractor`` whose value stream does not back-propagate into the shared features."""

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return super().forward_critic(features.detach())


class PPGPolicy(ActorCriticPolicy):
    """SB3 ``ActorCriticPolicy`` with an auxiliary value head on the policy latent.

    Accepts every keyword of :class:`~stable_baselines3.common.policies.ActorCriticPolicy`, plus:

    :param arch: ``"dual"`` (separate policy and value networks), ``"shared"`` (shared features
        extractor, trained by both losses) or ``"detach"`` (shared features, value stream detached).
        ``share_features_extractor`` follows from it and must not contradict it.
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        *args: Any,
        arch: str = "dual",
        share_features_extractor: bool | None = None,
        **kwargs: Any,
    ):
        if arch not in ARCHITECTURES:
            raise ValueError(f"arch must be one of {ARCHITECTURES}, got {arch!r}")
        shared = arch != "dual"
        if share_features_extractor is not None and share_features_extractor != shared:
            raise ValueError(
                f"share_features_extractor={share_features_extractor} contradicts arch={arch!r}: "
                "use arch='dual' for separate networks, 'shared' or 'detach' for a shared features extractor"
            )
        self.arch = arch
        super().__init__(  # type: ignore[misc]
            observation_space, action_space, lr_schedule, *args, share_features_extractor=shared, **kwargs
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["arch"] = self.arch
        return data

    def _build_mlp_extractor(self) -> None:
        extractor_class = DetachedCriticMlpExtractor if self.arch == "detach" else MlpExtractor
        self.mlp_extractor = extractor_class(
            self.features_dim, net_arch=self.net_arch, activation_fn=self.activation_fn, device=self.device
        )

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        # Build the aux head on a forked RNG stream: the rest of the model (and every later action
        # sample) then draws the same random numbers as SB3's PPO would with the same seed.
        with th.random.fork_rng(devices=[]):
            self.aux_value_net = nn.Linear(self.mlp_extractor.latent_dim_pi, 1)
            if self.ortho_init:
                self.aux_value_net.apply(lambda module: self.init_weights(module, gain=1.0))
        # The optimizer must also see the aux head's parameters
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)  # type: ignore[call-arg]

    def forward_aux(self, obs: PyTorchObs) -> tuple[Distribution, th.Tensor, th.Tensor]:
        """One pass through both networks for the auxiliary phase.

        :param obs: observations
        :return: action distribution, value (shape (batch, 1)) and auxiliary value (shape (batch, 1))
        """
        distribution, values, latent_pi = actor_critic_forward(self, obs)
        return distribution, values, self.aux_value_net(latent_pi)

    def predict_aux_values(self, obs: PyTorchObs) -> th.Tensor:
        """The auxiliary value head's prediction (on the policy network's features)."""
        features = super(ActorCriticPolicy, self).extract_features(obs, self.pi_features_extractor)
        return self.aux_value_net(self.mlp_extractor.forward_actor(features))


class PPGCnnPolicy(PPGPolicy):
    """:class:`PPGPolicy` with SB3's ``NatureCNN`` features extractor (image observations)."""

    def __init__(self, *args: Any, features_extractor_class: type = NatureCNN, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)


class MultiInputPPGPolicy(PPGPolicy):
    """:class:`PPGPolicy` with SB3's ``CombinedExtractor`` (Dict observations)."""

    def __init__(self, *args: Any, features_extractor_class: type = CombinedExtractor, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)


MlpPolicy = PPGPolicy
CnnPolicy = PPGCnnPolicy
MultiInputPolicy = MultiInputPPGPolicy

__all__ = ["ARCHITECTURES", "CnnPolicy", "MlpPolicy", "MultiInputPolicy", "PPGPolicy"]
