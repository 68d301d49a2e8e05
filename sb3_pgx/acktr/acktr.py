"""ACKTR: actor-critic with a Kronecker-factored trust region."""

from __future__ import annotations

import math
import warnings
from typing import Any, ClassVar

import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.distributions import DiagGaussianDistribution
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.policies import (
    ActorCriticCnnPolicy,
    ActorCriticPolicy,
    BasePolicy,
    MultiInputActorCriticPolicy,
)
from stable_baselines3.common.type_aliases import GymEnv, Schedule
from stable_baselines3.common.utils import explained_variance
from torch.nn import functional as F

from sb3_pgx.common.base import ClassNamedLearn
from sb3_pgx.common.checks import check_fraction, check_int, check_positive
from sb3_pgx.common.kfac import KFACPreconditioner
from sb3_pgx.common.utils import actor_critic_forward, normalized, policy_actions


class ACKTR(ClassNamedLearn, OnPolicyAlgorithm):
    """
    Actor Critic using Kronecker-Factored Trust Region (ACKTR).

    Paper: Wu, Mansimov, Liao, Grosse, Ba, "Scalable trust-region method for deep reinforcement learning using
    Kronecker-factored approximation", NIPS 2017, https://arxiv.org/abs/1708.05144 (K-FAC: Martens & Grosse 2015;
    seed 000 of this project).

    A2C's loss (policy gradient + ``vf_coef``·value loss − ``ent_coef``·entropy), one update per rollout, but the
    gradient of every Linear/Conv2d layer is preconditioned by a Kronecker-factored Fisher (see
    :mod:`sb3_pgx.common.kfac`). The factors are running averages (``stats_decay``) gathered on sampled-Fisher targets:
    actions sampled from the current policy for the policy head and a unit Gaussian around the prediction for the
    value head; their eigendecompositions are refreshed every ``kfac_update_freq`` updates. The state-independent
    log-std of a diagonal Gaussian policy takes its exact natural step (its Fisher is 2·I); other parameters outside
    Linear/Conv2d layers (gSDE's log-std) take the plain gradient. The step is applied by SGD with ``momentum`` and
    scaled so that its quadratic KL estimate ½ΔᵀF̂Δ stays within ``kl_clip`` (the paper's trust region), where Δ is
    the step actually taken, momentum included. Non-finite factors or losses, or a failed eigendecomposition, skip
    the update with a warning.

    :param policy: The policy model to use (MlpPolicy, CnnPolicy, MultiInputPolicy, ...)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: Step size η_max of the natural step (before the trust-region scaling), constant or schedule
    :param n_steps: Steps to run per environment per update
    :param gamma: Discount factor
    :param gae_lambda: Bias/variance trade-off of the Generalized Advantage Estimator (1: A2C's n-step returns)
    :param ent_coef: Entropy coefficient
    :param vf_coef: Value-loss coefficient (also weights the value head's sampled-Fisher loss)
    :param max_grad_norm: Maximum norm of the raw gradient (clipping before preconditioning)
    :param normalize_advantage: Whether to standardise the advantages over the rollout (on by default, unlike A2C:
        on CartPole-v1 it took 60k-step runs from ~120 to ~480 return)
    :param use_sde: Whether to use gSDE
    :param sde_sample_freq: Sample a new gSDE noise matrix every n steps (-1: only at rollout start)
    :param rollout_buffer_class: Rollout buffer class to use
    :param rollout_buffer_kwargs: Keyword arguments for the rollout buffer
    :param kfac_damping: Damping λ added to the Kronecker-factored Fisher
    :param stats_decay: Running-average factor of the K-FAC statistics, in [0, 1)
    :param kfac_update_freq: Recompute the factors' eigendecompositions every this many updates
    :param kl_clip: Trust region: largest quadratic KL estimate of a step
    :param momentum: Momentum of the SGD that applies the steps
    :param stats_window_size: Window size for the rollout logging (episodes)
    :param tensorboard_log: The log location for tensorboard (if None, no logging)
    :param policy_kwargs: Additional arguments passed to the policy on creation
    :param verbose: Verbosity level: 0 no output, 1 info, 2 debug
    :param seed: Seed for the pseudo random generators
    :param device: Device (cpu, cuda, ...) on which the code should be run
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": ActorCriticPolicy,
        "CnnPolicy": ActorCriticCnnPolicy,
        "MultiInputPolicy": MultiInputActorCriticPolicy,
    }
    policy: ActorCriticPolicy
    default_log_interval: ClassVar[int] = 100  # as A2C

    def __init__(
        self,
        policy: str | type[ActorCriticPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 0.25,
        n_steps: int = 20,
        gamma: float = 0.99,
        gae_lambda: float = 0.95,
        ent_coef: float = 0.01,
        vf_coef: float = 0.5,
        max_grad_norm: float = 0.5,
        normalize_advantage: bool = True,
        use_sde: bool = False,
        sde_sample_freq: int = -1,
        rollout_buffer_class: type[RolloutBuffer] | None = None,
        rollout_buffer_kwargs: dict[str, Any] | None = None,
        kfac_damping: float = 0.01,
        stats_decay: float = 0.95,
        kfac_update_freq: int = 10,
        kl_clip: float = 0.001,
        momentum: float = 0.9,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        check_int("n_steps", n_steps, 1)
        check_int("kfac_update_freq", kfac_update_freq, 1)
        check_positive("learning_rate", learning_rate)
        check_positive("kfac_damping", kfac_damping)
        check_positive("kl_clip", kl_clip)
        check_positive("max_grad_norm", max_grad_norm)
        check_positive("ent_coef", ent_coef, allow_zero=True)
        check_positive("vf_coef", vf_coef, allow_zero=True)
        check_fraction("stats_decay", stats_decay, closed_above=False)
        check_fraction("momentum", momentum, closed_above=False)
        check_fraction("gamma", gamma)
        check_fraction("gae_lambda", gae_lambda)
        policy_kwargs = dict(policy_kwargs or {})
        # the K-FAC step is applied by SGD with momentum
        policy_kwargs.setdefault("optimizer_class", th.optim.SGD)
        policy_kwargs.setdefault("optimizer_kwargs", dict(momentum=momentum))
        self.kfac_damping = kfac_damping
        self.stats_decay = stats_decay
        self.kfac_update_freq = kfac_update_freq
        self.kl_clip = kl_clip
        self.momentum = momentum
        self.normalize_advantage = normalize_advantage
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            n_steps=n_steps,
            gamma=gamma,
            gae_lambda=gae_lambda,
            ent_coef=ent_coef,
            vf_coef=vf_coef,
            max_grad_norm=max_grad_norm,
            use_sde=use_sde,
            sde_sample_freq=sde_sample_freq,
            rollout_buffer_class=rollout_buffer_class,
            rollout_buffer_kwargs=rollout_buffer_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=False,
            supported_action_spaces=(spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary),
        )
        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        super()._setup_model()
        # A diagonal Gaussian's state-independent log-std has the exact Fisher block 2·I (E[(z² − 1)²] = 2 for
        # z ~ N(0, 1), whatever the state), so it takes its natural step inside the trust region like the layers.
        # With the raw gradient at K-FAC's learning rate, outside the region, the std of a Hopper-v5 policy grew to
        # ~10 within 300k steps. (gSDE's log-std is no such block: it keeps the plain gradient.)
        exact_blocks = {}
        if isinstance(self.policy.action_dist, DiagGaussianDistribution):
            exact_blocks["log_std"] = (self.policy.log_std, 2.0)
        self.kfac = KFACPreconditioner(
            self.policy, self.kfac_damping, self.stats_decay, self.kfac_update_freq, exact_blocks=exact_blocks
        )

    def _update_fisher_statistics(self, observations: Any) -> None:
        """Back-propagate the sampled-Fisher loss through the network with the K-FAC hooks recording."""
        with self.kfac.record():
            distribution, values, _ = actor_critic_forward(self.policy, observations)
            sampled = distribution.get_actions(deterministic=False).detach()
            policy_fisher = -distribution.log_prob(sampled).mean()
            noise = th.randn_like(values)
            value_fisher = 0.5 * F.mse_loss(values, (values + noise).detach())
            self.policy.optimizer.zero_grad()
            (policy_fisher + self.vf_coef * value_fisher).backward()
        self.policy.optimizer.zero_grad()

    def train(self) -> None:
        """One K-FAC natural-gradient step of A2C's loss on the whole rollout."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        learning_rate = self.lr_schedule(self._current_progress_remaining)
        data = next(self.rollout_buffer.get(batch_size=None))

        self._update_fisher_statistics(data.observations)

        distribution, values, _ = actor_critic_forward(self.policy, data.observations)
        log_prob = distribution.log_prob(policy_actions(data.actions, self.action_space))
        advantages = normalized(data.advantages, self.normalize_advantage)
        policy_loss = -(advantages * log_prob).mean()
        value_loss = F.mse_loss(data.returns, values.flatten())
        entropy = distribution.entropy()
        entropy_loss = -th.mean(-log_prob) if entropy is None else -th.mean(entropy)
        loss = policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss

        step_kl, scale = float("nan"), 0.0
        self.policy.optimizer.zero_grad()
        if th.isfinite(loss):
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            natural = self.kfac.natural_gradients()
            if natural is not None:
                step_kl, scale = self._trust_region_scale(natural, learning_rate)
        if scale > 0:
            self.kfac.write_gradients(natural)  # type: ignore[arg-type]
            # the whole heavy-ball step lr·(momentum·buffer + gradient) shrinks by `scale`: scale both parts
            # (parameters outside the preconditioner's blocks keep their plain gradient)
            for p in self.policy.parameters():
                if p.grad is not None:
                    p.grad.mul_(scale)
                buffer = self._momentum_buffer(p)
                if buffer is not None:
                    buffer.mul_(scale)
            self.policy.optimizer.step()
        else:
            warnings.warn("ACKTR: non-finite loss, factors or step; update skipped (weights unchanged)")
        self.policy.optimizer.zero_grad()
        self._n_updates += 1

        self.logger.record("train/policy_loss", policy_loss.item())
        self.logger.record("train/value_loss", value_loss.item())
        self.logger.record("train/entropy_loss", entropy_loss.item())
        self.logger.record("train/kl_estimate", step_kl)
        self.logger.record("train/step_scale", scale)
        self.logger.record(
            "train/explained_variance",
            explained_variance(self.rollout_buffer.values.flatten(), self.rollout_buffer.returns.flatten()),
        )
        if hasattr(self.policy, "log_std"):
            self.logger.record("train/std", th.exp(self.policy.log_std).mean().item())
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")

    def _momentum(self) -> float:
        return float(self.policy.optimizer.param_groups[0].get("momentum", 0.0))

    def _momentum_buffer(self, parameter: th.Tensor) -> th.Tensor | None:
        return self.policy.optimizer.state.get(parameter, {}).get("momentum_buffer")

    def _trust_region_scale(self, natural: dict[str, th.Tensor], learning_rate: float) -> tuple[float, float]:
        """(½ΔᵀF̂Δ of the unscaled step, the factor that keeps it within ``kl_clip``).

        The step the optimizer takes is Δ = η·(μ·b + x): the natural gradient x = F̂⁻¹g plus momentum μ times the
        momentum buffer b (the previous step / η). Bounding ½ηxᵀF̂x alone, as a step without momentum would, lets the
        accumulated step grow ~1/(1 − μ) times past the region: with μ = 0.9 the LunarLander-v3 policy collapsed to
        a deterministic one within 4k steps. ½ΔᵀF̂Δ sums the preconditioner's blocks; other parameters add nothing.
        Returns a zero factor when the estimate is not finite.
        """
        if not all(th.isfinite(m).all() for m in natural.values()):
            return float("nan"), 0.0
        momentum = self._momentum()
        direction = natural
        if momentum > 0:
            buffers = self.kfac.block_tensors(self._momentum_buffer)
            direction = {name: x + momentum * buffers[name] if name in buffers else x for name, x in natural.items()}
        quadratic_kl = 0.5 * learning_rate**2 * self.kfac.quadratic_form(direction)
        if not (quadratic_kl >= 0 and math.isfinite(quadratic_kl)):
            return float("nan"), 0.0
        scale = min(1.0, (self.kl_clip / quadratic_kl) ** 0.5) if quadratic_kl > 0 else 1.0
        return quadratic_kl * scale**2, scale

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "policy.optimizer", "kfac"], []
