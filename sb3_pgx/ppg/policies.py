"""Actor-critic policies for PPG: SB3's ``ActorCriticPolicy`` plus an auxiliary value head.

The auxiliary value head sits on the *policy* network's latent features; during PPG's
auxiliary phase it is trained to predict the value targets, which distils value information
into the policy's representation (Cobbe et al. 2020, section 3).

Architectures (``arch``), as in the paper's section 3 and the reference code (openai/phasic-policy-gradient):

* ``"dual"`` (default): separate policy and value networks, each with its own features extractor and MLP
  (``net_arch``'s ``pi`` and ``vf`` layers); the auxiliary head sits on the policy network.
* ``"shared"``: one network, the features extractor followed by a trunk of ``net_arch``'s layers, feeds the action,
  value and auxiliary heads; the value loss also trains the trunk.
* ``"detach"``: the same single network, but the value head sees the trunk's output through ``detach()``, so only
  policy-side losses (clipped surrogate, auxiliary value, clone KL) shape it.
* ``"shared_extractor"``: SB3's ``share_features_extractor=True`` layout (SB3 PPO's default): one features extractor,
  separate policy and value MLPs. With ``MlpPolicy`` (whose extractor has no parameters) it is two networks.

For ``"shared"`` and ``"detach"`` the trunk is ``net_arch`` when it is a list, or its ``pi`` layers when it is a
dict (a ``vf`` entry must then equal ``pi``). With ``CnnPolicy``'s default ``net_arch=[]`` the trunk is the CNN.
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

from sb3_pgx.common.natural import actor_parameters
from sb3_pgx.common.utils import actor_critic_forward

ARCHITECTURES = ("dual", "shared", "detach", "shared_extractor")


def resolve_arch(arch: str | None, share_features_extractor: bool | None) -> str:
    """``arch`` checked, or chosen from SB3's ``share_features_extractor`` when ``None`` (``True``: SB3's layout,
    ``"shared_extractor"``)."""
    if arch is None:
        return "shared_extractor" if share_features_extractor else "dual"
    if arch not in ARCHITECTURES:
        raise ValueError(f"arch must be one of {ARCHITECTURES}, got {arch!r}")
    return arch


class TrunkMlpExtractor(MlpExtractor):
    """One MLP trunk whose output is both the policy latent and the value latent (``policy_net`` is the trunk,
    ``value_net`` is empty).

    :param feature_dim: size of the features
    :param trunk: hidden layer sizes of the trunk
    :param activation_fn: activation after each hidden layer
    :param detach_critic: give the value head the trunk's output through ``detach()``
    :param device: torch device
    """

    def __init__(
        self,
        feature_dim: int,
        trunk: list[int],
        activation_fn: type[nn.Module],
        detach_critic: bool = False,
        device: th.device | str = "auto",
    ):
        super().__init__(feature_dim, net_arch=dict(pi=trunk, vf=[]), activation_fn=activation_fn, device=device)
        self.latent_dim_vf = self.latent_dim_pi
        self.detach_critic = detach_critic

    def _critic_latent(self, latent: th.Tensor) -> th.Tensor:
        return latent.detach() if self.detach_critic else latent

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        latent = self.policy_net(features)
        return latent, self._critic_latent(latent)

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return self._critic_latent(self.policy_net(features))


def trunk_layers(net_arch: list[int] | dict[str, list[int]]) -> list[int]:
    """The hidden layers of a single-network (``shared``/``detach``) policy's trunk from SB3's ``net_arch``."""
    if not isinstance(net_arch, dict):
        return list(net_arch)
    pi, vf = list(net_arch.get("pi", [])), net_arch.get("vf")
    if vf is not None and list(vf) != pi:
        raise ValueError(
            f"net_arch={net_arch!r}: arch='shared' and 'detach' use one trunk for both heads, so net_arch must be a list "
            "or a dict whose 'vf' layers equal its 'pi' layers (use arch='dual' for separate networks)"
        )
    return pi


class PPGPolicy(ActorCriticPolicy):
    """SB3 ``ActorCriticPolicy`` with an auxiliary value head on the policy latent.

    Accepts every keyword of :class:`~stable_baselines3.common.policies.ActorCriticPolicy`, plus:

    :param arch: ``"dual"`` (separate policy and value networks), ``"shared"`` (one network with action, value
        and auxiliary heads, trained by every loss), ``"detach"`` (one network, value head on the detached trunk) or
        ``"shared_extractor"`` (SB3's shared features extractor with separate MLPs); see the module docstring.
        ``None``: ``"shared_extractor"`` when ``share_features_extractor=True`` is given, ``"dual"`` otherwise.
        ``share_features_extractor`` follows from it and must not contradict it.
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        *args: Any,
        arch: str | None = None,
        share_features_extractor: bool | None = None,
        **kwargs: Any,
    ):
        arch = resolve_arch(arch, share_features_extractor)
        shared = arch != "dual"
        if share_features_extractor is not None and share_features_extractor != shared:
            raise ValueError(
                f"share_features_extractor={share_features_extractor} contradicts arch={arch!r}: "
                "use arch='dual' for separate networks, 'shared', 'detach' or 'shared_extractor' for a shared features "
                "extractor"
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
        if self.arch in ("dual", "shared_extractor"):
            self.mlp_extractor = MlpExtractor(
                self.features_dim, net_arch=self.net_arch, activation_fn=self.activation_fn, device=self.device
            )
        else:
            self.mlp_extractor = TrunkMlpExtractor(
                self.features_dim,
                trunk_layers(self.net_arch),
                self.activation_fn,
                detach_critic=self.arch == "detach",
                device=self.device,
            )

    def network_parameters(self) -> list[list[nn.Parameter]]:
        """The parameters of each network, for gradient clipping per network: ``[policy network (with the
        auxiliary head), value network]`` for ``"dual"``, ``"detach"`` (whose value head takes no gradient into
        the trunk) and ``"shared_extractor"`` with a parameter-free extractor; one group with every parameter for
        ``"shared"`` and for ``"shared_extractor"`` with a trained extractor (a CNN), whose parameters both losses
        train."""
        trained_extractor = any(p.numel() > 0 for p in self.features_extractor.parameters())
        if self.arch == "shared" or (self.arch == "shared_extractor" and trained_extractor):
            return [list(self.parameters())]
        policy_side = {id(p): p for p in [*actor_parameters(self), *self.aux_value_net.parameters()]}
        value_side = [p for p in self.parameters() if id(p) not in policy_side]
        return [list(policy_side.values()), value_side]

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
