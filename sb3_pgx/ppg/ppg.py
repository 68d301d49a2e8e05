"""Phasic Policy Gradient (PPG)."""

from __future__ import annotations

import io
import pathlib
import warnings
from dataclasses import dataclass, field
from typing import Any, ClassVar

import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, RolloutBufferSamples, Schedule
from stable_baselines3.common.utils import FloatSchedule, update_learning_rate
from torch.nn import functional as F

from sb3_pgx.common.base import PgxAlgorithmMixin, guarded_step
from sb3_pgx.common.checks import check_common_keywords, check_int, check_positive
from sb3_pgx.common.distributions import DistributionSnapshot, kl_divergence
from sb3_pgx.common.utils import normalized, policy_actions, record_mean
from sb3_pgx.ppg.aux_buffer import AuxiliaryBuffer
from sb3_pgx.ppg.policies import CnnPolicy, MlpPolicy, MultiInputPolicy, PPGPolicy, resolve_arch

ADVANTAGE_NORMALIZATIONS = ("minibatch", "rollout")


@dataclass
class PolicyPhaseStats:
    """Per-minibatch values of one policy phase, logged as their means."""

    pg_losses: list[float] = field(default_factory=list)
    entropy_losses: list[float] = field(default_factory=list)
    value_losses: list[float] = field(default_factory=list)
    approx_kl_divs: list[float] = field(default_factory=list)
    clip_fractions: list[float] = field(default_factory=list)


class PPG(PgxAlgorithmMixin, PPO):
    """
    Phasic Policy Gradient (PPG).

    Paper: Cobbe, Hilton, Klimov, Schulman, "Phasic Policy Gradient", ICML 2021, https://arxiv.org/abs/2009.04416
    (Algorithm 1; "Planetary Lander Using Phasic Policy Gradient Algorithm" applies it to LunarLander).

    PPG alternates two phases. The *policy phase* runs ``n_policy_iterations`` (N_pi) ordinary PPO
    iterations, except that the clipped policy objective is optimised for ``n_epochs`` (E_pi) epochs and
    the value loss for ``n_value_epochs`` (E_V) epochs over the same minibatches; each rollout's
    (observation, value target) pairs go into an auxiliary buffer. The *auxiliary phase* then snapshots
    the policy on every buffered state and, for ``n_aux_epochs`` (E_aux) epochs, minimises

        L_joint = ½·E[(V_aux(s) − V_targ)²] + beta_clone · E[KL(pi_old(.|s) ‖ pi(.|s))]   (policy network)
        L_value = ½·E[(V(s) − V_targ)²]                                                  (value network)

    with its own Adam optimiser (the paper's equations 2-3 and the reference code's ½). Environment steps are only
    taken in the policy phase, so the auxiliary phase never advances ``num_timesteps``.

    Gradient clipping is per network (``clip_per_network=True``): with ``arch="dual"`` or ``"detach"`` the policy
    network (with the auxiliary head) and the value network are clipped to ``max_grad_norm`` each, so the value
    network's error, whose gradient norm is often hundreds of times the policy's on raw returns, never shrinks the
    policy's step. The reference code (openai/phasic-policy-gradient ``ppg.py``) does not clip at all
    (``max_grad_norm=None``); SB3's PPO clips one norm over every parameter (``clip_per_network=False``).

    With ``n_epochs == n_value_epochs``, ``n_aux_epochs=0``, ``target_kl=None`` and one clipping group, PPG performs
    exactly the updates of SB3's PPO on the same policy network (same seed, same parameters): stock
    ``PPO("MlpPolicy")`` is ``arch="shared_extractor", clip_per_network=False`` (SB3's default layout), and
    ``arch="shared"`` (one group by construction) is PPO on PPG's single-network policy. With ``target_kl`` set
    they differ after an early stop: SB3's PPO then ends the whole iteration, PPG stops only the policy epochs and
    keeps the value epochs (E_V counts on its own).

    :param policy: The policy model to use (MlpPolicy, CnnPolicy, MultiInputPolicy, or a ``PPGPolicy`` subclass)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: Learning rate of the policy phase, a constant or a schedule of the remaining
        progress (from 1 to 0)
    :param n_steps: Steps to run per environment per update (rollout size is ``n_steps * n_envs``)
    :param batch_size: Minibatch size of the policy phase
    :param n_epochs: E_pi, epochs over each rollout for the clipped policy objective (PPO's ``n_epochs``)
    :param gamma: Discount factor
    :param gae_lambda: Bias/variance trade-off of the Generalized Advantage Estimator
    :param clip_range: Clipping parameter of the surrogate, a constant or a schedule
    :param clip_range_vf: Clipping parameter of the value function (policy phase), ``None`` for no clipping;
        as in PPO it depends on the reward scale
    :param normalize_advantage: Whether to normalise the advantages (per minibatch or per rollout, see
        ``advantage_normalization``)
    :param advantage_normalization: ``"minibatch"`` (SB3's PPO: each minibatch standardised on its own) or
        ``"rollout"`` (the reference code: the whole rollout standardised once, before the epochs)
    :param ent_coef: Entropy coefficient of the policy phase
    :param vf_coef: Value-loss coefficient in the policy phase (matters when the loss terms share parameters)
    :param max_grad_norm: Maximum gradient norm (both phases), per network or joint (``clip_per_network``);
        ``None``: no clipping (as the reference code)
    :param use_sde: Whether to use generalized State Dependent Exploration (gSDE)
    :param sde_sample_freq: Sample a new noise matrix every n steps when using gSDE (-1: only at rollout start)
    :param rollout_buffer_class: Rollout buffer class to use (``None``: chosen automatically)
    :param rollout_buffer_kwargs: Keyword arguments for the rollout buffer
    :param target_kl: Stop the *policy* epochs of an iteration early when the approximate KL(π_old ‖ π) of a
        minibatch exceeds ``1.5 * target_kl`` (PPO's early stopping, with SB3's estimator from the log-probabilities of
        whole actions, so summed over action dimensions); the remaining value epochs still run. ``None``: off
    :param n_policy_iterations: N_pi, policy-phase iterations (rollouts) between auxiliary phases
    :param n_value_epochs: E_V, epochs over each rollout for the value loss in the policy phase
    :param n_aux_epochs: E_aux, epochs over the auxiliary buffer per auxiliary phase (0 disables the phase)
    :param beta_clone: Weight of the behaviour-cloning KL that keeps the policy still during the auxiliary phase
    :param aux_batch_size: Minibatch size of the auxiliary phase (``None``: ``batch_size``)
    :param aux_learning_rate: Learning rate of the auxiliary-phase Adam, constant or schedule
        (``None``: ``learning_rate``)
    :param aux_optimizer_kwargs: Keyword arguments of the auxiliary-phase Adam (``None``: ``dict(eps=1e-5)``, SB3's
        Adam eps for PPO; the reference code uses PyTorch's default 1e-8)
    :param normalize_aux_targets: Train the auxiliary value head on value targets standardised over the
        auxiliary buffer. This keeps the auxiliary loss O(1) whatever the reward scale, so ``beta_clone`` means
        the same on LunarLander (returns in the hundreds) as on Procgen (normalised rewards); without it the
        auxiliary loss swamps the clone KL unless rewards are normalised. The true value head always fits raw targets.
    :param arch: ``"dual"`` (separate policy and value networks), ``"shared"`` (one network with action, value and
        auxiliary heads), ``"detach"`` (one network, value head on the detached trunk) or ``"shared_extractor"`` (SB3's
        shared features extractor with separate MLPs); see :mod:`sb3_pgx.ppg.policies`. ``None``:
        ``"shared_extractor"`` if ``policy_kwargs`` sets SB3's ``share_features_extractor=True``, else ``"dual"``
    :param clip_per_network: Clip the policy network's and the value network's gradients separately (default),
        or, ``False``, one norm over all parameters as SB3's PPO (with ``arch="shared"``, or ``"shared_extractor"``
        with a CNN, there is one network and both are the same)
    :param stats_window_size: Window size for the rollout logging (episodes)
    :param tensorboard_log: The log location for tensorboard (if None, no logging)
    :param policy_kwargs: Additional arguments passed to the policy on creation
    :param verbose: Verbosity level: 0 no output, 1 info, 2 debug
    :param seed: Seed for the pseudo random generators
    :param device: Device (cpu, cuda, ...) on which the code should be run
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": MlpPolicy,
        "CnnPolicy": CnnPolicy,
        "MultiInputPolicy": MultiInputPolicy,
    }
    policy: PPGPolicy

    def __init__(
        self,
        policy: str | type[PPGPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 3e-4,
        n_steps: int = 2048,
        batch_size: int = 64,
        n_epochs: int = 4,
        gamma: float = 0.99,
        gae_lambda: float = 0.95,
        clip_range: float | Schedule = 0.2,
        clip_range_vf: float | Schedule | None = None,
        normalize_advantage: bool = True,
        advantage_normalization: str = "minibatch",
        ent_coef: float = 0.0,
        vf_coef: float = 0.5,
        max_grad_norm: float | None = 0.5,
        use_sde: bool = False,
        sde_sample_freq: int = -1,
        rollout_buffer_class: type | None = None,
        rollout_buffer_kwargs: dict[str, Any] | None = None,
        target_kl: float | None = None,
        n_policy_iterations: int = 8,
        n_value_epochs: int = 4,
        n_aux_epochs: int = 6,
        beta_clone: float = 1.0,
        aux_batch_size: int | None = None,
        aux_learning_rate: float | Schedule | None = None,
        aux_optimizer_kwargs: dict[str, Any] | None = None,
        normalize_aux_targets: bool = True,
        arch: str | None = None,
        clip_per_network: bool = True,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        check_common_keywords(
            n_steps=n_steps,
            learning_rate=learning_rate,
            gamma=gamma,
            gae_lambda=gae_lambda,
            ent_coef=ent_coef,
            vf_coef=vf_coef,
        )
        check_int("batch_size", batch_size, 1)
        check_int("n_epochs", n_epochs, 0)
        check_int("n_value_epochs", n_value_epochs, 0)
        check_int("n_aux_epochs", n_aux_epochs, 0)
        check_int("n_policy_iterations", n_policy_iterations, 1)
        if aux_batch_size is not None:
            check_int("aux_batch_size", aux_batch_size, 1)
        if advantage_normalization not in ADVANTAGE_NORMALIZATIONS:
            raise ValueError(
                f"advantage_normalization must be one of {ADVANTAGE_NORMALIZATIONS}, got {advantage_normalization!r}"
            )
        if normalize_advantage and advantage_normalization == "minibatch" and batch_size < 2:
            raise ValueError("batch_size must be > 1 when normalize_advantage=True (advantages are normalised per minibatch)")
        self.advantage_normalization = advantage_normalization
        check_positive("beta_clone", beta_clone, allow_zero=True)
        check_positive("max_grad_norm", max_grad_norm, allow_none=True)
        if not isinstance(clip_per_network, bool):
            raise TypeError(f"clip_per_network must be a bool, got {type(clip_per_network).__name__}")
        check_positive("clip_range", clip_range)
        check_positive("clip_range_vf", clip_range_vf, allow_none=True)
        check_positive("target_kl", target_kl, allow_none=True)
        check_positive("aux_learning_rate", aux_learning_rate, allow_none=True)

        policy_kwargs = dict(policy_kwargs or {})
        if arch is not None and policy_kwargs.get("arch", arch) != arch:
            raise ValueError(f"arch={arch!r} contradicts policy_kwargs['arch']={policy_kwargs['arch']!r}")
        arch = resolve_arch(policy_kwargs.get("arch", arch), policy_kwargs.get("share_features_extractor"))
        policy_kwargs["arch"] = arch

        self.n_policy_iterations = n_policy_iterations
        self.n_value_epochs = n_value_epochs
        self.n_aux_epochs = n_aux_epochs
        self.beta_clone = float(beta_clone)
        self.aux_batch_size = batch_size if aux_batch_size is None else aux_batch_size
        self.aux_learning_rate = learning_rate if aux_learning_rate is None else aux_learning_rate
        if aux_optimizer_kwargs is not None and not isinstance(aux_optimizer_kwargs, dict):
            raise TypeError(f"aux_optimizer_kwargs must be a dict or None, got {type(aux_optimizer_kwargs).__name__}")
        self.aux_optimizer_kwargs = dict(eps=1e-5) if aux_optimizer_kwargs is None else dict(aux_optimizer_kwargs)
        self.normalize_aux_targets = normalize_aux_targets
        self.arch = arch
        self.clip_per_network = clip_per_network
        # Phase bookkeeping (saved with the model)
        self._phase_iteration = 0
        self._n_aux_phases = 0

        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            n_steps=n_steps,
            batch_size=batch_size,
            n_epochs=n_epochs,
            gamma=gamma,
            gae_lambda=gae_lambda,
            clip_range=clip_range,
            clip_range_vf=clip_range_vf,
            normalize_advantage=normalize_advantage,
            ent_coef=ent_coef,
            vf_coef=vf_coef,
            max_grad_norm=max_grad_norm,  # type: ignore[arg-type]
            use_sde=use_sde,
            sde_sample_freq=sde_sample_freq,
            rollout_buffer_class=rollout_buffer_class,
            rollout_buffer_kwargs=rollout_buffer_kwargs,
            target_kl=target_kl,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=False,
        )
        self._check_batch_fits_rollout(batch_size)
        self._check_batch_fits_rollout(self.aux_batch_size, "aux_batch_size", n_rollouts=n_policy_iterations)
        if _init_setup_model:
            self._setup_model()

    def _maybe_recommend_cpu(self, mlp_class_name: str = "PPGPolicy") -> None:
        # SB3 recommends the CPU for MLP policies by the policy's class name; PPG's MlpPolicy is PPGPolicy
        super()._maybe_recommend_cpu(mlp_class_name)

    def _setup_model(self) -> None:
        super()._setup_model()
        self.aux_lr_schedule = FloatSchedule(self.aux_learning_rate)
        self.aux_optimizer = th.optim.Adam(self.policy.parameters(), lr=self.aux_lr_schedule(1), **self.aux_optimizer_kwargs)
        self.aux_buffer = AuxiliaryBuffer(device=self.device)
        # the parameter groups whose gradients are clipped separately (one group: SB3's joint norm)
        self.clipping_groups = self.policy.network_parameters() if self.clip_per_network else [list(self.policy.parameters())]

    def train(self) -> None:
        """One policy-phase iteration on the current rollout; every N_pi-th call ends with an auxiliary phase."""
        self.policy.set_training_mode(True)
        self._train_policy_phase()
        self._phase_iteration += 1
        if self.n_aux_epochs > 0:
            self.aux_buffer.add(self.rollout_buffer)
        if self._phase_iteration >= self.n_policy_iterations:
            if self.n_aux_epochs > 0 and len(self.aux_buffer) > 0:
                self._train_aux_phase()
            self.aux_buffer.reset()
            self._phase_iteration = 0
        self.logger.record("train/phase_iteration", self._phase_iteration)

    # ------------------------------------------------------------------ policy phase
    def _train_policy_phase(self) -> None:
        """PPO's update with separate epoch counts for the policy (E_pi) and value (E_V) losses."""
        self._update_learning_rate(self.policy.optimizer)
        clip_range = self.clip_range(self._current_progress_remaining)  # type: ignore[operator]
        clip_range_vf = None
        if self.clip_range_vf is not None:
            clip_range_vf = self.clip_range_vf(self._current_progress_remaining)  # type: ignore[operator]
        self._normalize_rollout_advantages()

        stats = PolicyPhaseStats()
        train_policy = True
        loss = th.zeros(())
        for epoch in range(max(self.n_epochs, self.n_value_epochs)):
            train_policy = train_policy and epoch < self.n_epochs
            train_value = epoch < self.n_value_epochs
            for rollout_data in self.rollout_buffer.get(self.batch_size):
                values, log_prob, entropy = self._evaluate(rollout_data, train_policy, train_value)
                loss = th.zeros((), device=self.device)
                if train_policy:
                    assert log_prob is not None
                    policy_loss, approx_kl_div = self._policy_loss(rollout_data, log_prob, entropy, clip_range, stats)
                    if self.target_kl is not None and approx_kl_div > 1.5 * self.target_kl:
                        # PPO's early stopping, applied to the policy epochs only
                        train_policy = False
                        if self.verbose >= 1:
                            print(f"Early stopping of the policy epochs at epoch {epoch}: approx kl {approx_kl_div:.3f}")
                        if not train_value:
                            break
                    else:
                        loss = loss + policy_loss
                if train_value:
                    assert values is not None
                    loss = loss + self.vf_coef * self._value_loss(rollout_data, values.flatten(), clip_range_vf, stats)
                if loss.requires_grad:
                    self._optimizer_step(self.policy.optimizer, loss)
            self._n_updates += 1
            if not train_policy and epoch + 1 >= self.n_value_epochs:
                break

        record_mean(self.logger, "train/entropy_loss", stats.entropy_losses)
        record_mean(self.logger, "train/policy_gradient_loss", stats.pg_losses)
        record_mean(self.logger, "train/value_loss", stats.value_losses)
        record_mean(self.logger, "train/approx_kl", stats.approx_kl_divs)
        record_mean(self.logger, "train/clip_fraction", stats.clip_fractions)
        self.logger.record("train/loss", loss.item())
        self._record_rollout_fit()
        self.logger.record("train/clip_range", clip_range)
        if clip_range_vf is not None:
            self.logger.record("train/clip_range_vf", clip_range_vf)

    def _evaluate(
        self, rollout_data: RolloutBufferSamples, policy: bool, value: bool
    ) -> tuple[th.Tensor | None, th.Tensor | None, th.Tensor | None]:
        """Values, log-probabilities and entropy of a minibatch; only the values or only the policy's terms when the
        epoch trains one loss (past E_V, or past E_pi and after an early stop): the other network's forward pass
        would add nothing to the gradient (with separate networks it is a whole second network; the updates are the same
        for networks without dropout or batch normalisation, whose training mode draws or counts per pass)."""
        if not policy:
            return self.policy.predict_values(rollout_data.observations), None, None
        actions = policy_actions(rollout_data.actions, self.action_space)
        if value:
            return self.policy.evaluate_actions(rollout_data.observations, actions)
        distribution = self.policy.get_distribution(rollout_data.observations)
        return None, distribution.log_prob(actions), distribution.entropy()

    @property
    def _normalize_per_minibatch(self) -> bool:
        return self.normalize_advantage and self.advantage_normalization == "minibatch"

    def _normalize_rollout_advantages(self) -> None:
        """``advantage_normalization="rollout"``: standardise the advantages once over the whole rollout."""
        if self.normalize_advantage and self.advantage_normalization == "rollout":
            advantages = self.rollout_buffer.advantages
            self.rollout_buffer.advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)

    def _policy_loss(
        self,
        rollout_data: RolloutBufferSamples,
        log_prob: th.Tensor,
        entropy: th.Tensor | None,
        clip_range: float,
        stats: PolicyPhaseStats,
    ) -> tuple[th.Tensor, float]:
        """PPO's clipped surrogate plus the entropy term on one minibatch, and its approximate KL (for early stopping)."""
        advantages = normalized(rollout_data.advantages, self._normalize_per_minibatch)
        log_ratio = log_prob - rollout_data.old_log_prob
        ratio = th.exp(log_ratio)
        policy_loss = -th.min(advantages * ratio, advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range)).mean()
        entropy_loss = -th.mean(-log_prob) if entropy is None else -th.mean(entropy)
        with th.no_grad():
            approx_kl_div = th.mean((ratio - 1) - log_ratio).item()
        stats.pg_losses.append(policy_loss.item())
        stats.entropy_losses.append(entropy_loss.item())
        stats.clip_fractions.append(th.mean((th.abs(ratio - 1) > clip_range).float()).item())
        stats.approx_kl_divs.append(approx_kl_div)
        return policy_loss + self.ent_coef * entropy_loss, approx_kl_div

    def _value_loss(
        self, rollout_data: RolloutBufferSamples, values: th.Tensor, clip_range_vf: float | None, stats: PolicyPhaseStats
    ) -> th.Tensor:
        """The value network's loss on one minibatch (PPO's, with its optional value clipping)."""
        if clip_range_vf is None:
            values_pred = values
        else:
            values_pred = rollout_data.old_values + th.clamp(values - rollout_data.old_values, -clip_range_vf, clip_range_vf)
        value_loss = F.mse_loss(rollout_data.returns, values_pred)
        stats.value_losses.append(value_loss.item())
        return value_loss

    # ------------------------------------------------------------------ auxiliary phase
    @th.no_grad()
    def _snapshot_policy(self) -> DistributionSnapshot:
        """pi_old(.|s) for every state of the auxiliary buffer, taken after the policy phase."""
        chunks = [
            DistributionSnapshot.of(self.policy.get_distribution(batch.observations))
            for batch in self.aux_buffer.get(max(self.aux_batch_size, 1024), shuffle=False)
        ]
        return DistributionSnapshot.cat(chunks)

    def _aux_target_stats(self) -> tuple[float, float]:
        """Mean and std used to standardise the auxiliary head's targets (0 and 1 when disabled)."""
        if not self.normalize_aux_targets:
            return 0.0, 1.0
        returns = self.aux_buffer.all_returns()
        return float(returns.mean()), float(returns.std()) + 1e-8

    def _train_aux_phase(self) -> None:
        """E_aux epochs of L_joint (policy network) + L_value (value network) over the auxiliary buffer."""
        update_learning_rate(self.aux_optimizer, self.aux_lr_schedule(self._current_progress_remaining))
        old_policy = self._snapshot_policy()
        aux_mean, aux_std = self._aux_target_stats()
        aux_value_losses, clone_kls, value_losses = [], [], []
        for _ in range(self.n_aux_epochs):
            for batch in self.aux_buffer.get(self.aux_batch_size):
                distribution, values, aux_values = self.policy.forward_aux(batch.observations)
                aux_value_loss = 0.5 * F.mse_loss(aux_values.flatten(), (batch.returns - aux_mean) / aux_std)
                clone_kl = kl_divergence(old_policy[th.as_tensor(batch.indices)], distribution).mean()
                value_loss = 0.5 * F.mse_loss(values.flatten(), batch.returns)
                self._optimizer_step(self.aux_optimizer, aux_value_loss + self.beta_clone * clone_kl + value_loss)
                aux_value_losses.append(aux_value_loss.item())
                clone_kls.append(clone_kl.item())
                value_losses.append(value_loss.item())
        self._n_aux_phases += 1
        record_mean(self.logger, "train/aux_value_loss", aux_value_losses)
        record_mean(self.logger, "train/clone_kl", clone_kls)
        record_mean(self.logger, "train/aux_phase_value_loss", value_losses)
        self.logger.record("train/n_aux_phases", self._n_aux_phases)

    # ------------------------------------------------------------------ helpers
    def _optimizer_step(self, optimizer: th.optim.Optimizer, loss: th.Tensor) -> None:
        """Gradient step with clipping per group; a non-finite loss or gradient skips the step (weights untouched)."""
        guarded_step(optimizer, loss, type(self).__name__, self.clipping_groups, self.max_grad_norm)

    def _excluded_save_params(self) -> list[str]:
        # The auxiliary buffer holds raw observations of up to N_pi rollouts; like SB3's rollout buffer it is
        # not saved. After loading, the current phase continues with the rollouts collected from then on.
        return [*super()._excluded_save_params(), "aux_buffer", "aux_lr_schedule", "clipping_groups"]

    @classmethod
    def load(  # type: ignore[override]
        cls,
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        **kwargs: Any,
    ) -> PPG:
        """SB3's ``load``; a model saved by sb3-pgx 0.1 (before per-network clipping) keeps its behaviour where it
        can (see :func:`earlier_version_overrides`)."""
        overrides = earlier_version_overrides(path, device)
        # a saved entry is replaced through custom_objects; one the zip lacks is set as a keyword
        missing = {key: overrides.pop(key) for key in ("clip_per_network",) if key in overrides}
        return super().load(  # type: ignore[return-value]
            path,
            env=env,
            device=device,
            custom_objects={**overrides, **(custom_objects or {})},
            print_system_info=print_system_info,
            force_reset=force_reset,
            **{**missing, **kwargs},
        )

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, torch_vars = super()._get_torch_save_params()
        return [*state_dicts, "aux_optimizer"], torch_vars


def earlier_version_overrides(path: str | pathlib.Path | io.BufferedIOBase, device: th.device | str = "cpu") -> dict[str, Any]:
    """What a zip saved by sb3-pgx 0.1 needs to load and train as it did (empty for later zips).

    Such a zip has no ``clip_per_network``: it clipped one joint norm, so ``clip_per_network=False``. Its
    ``"shared"`` and ``"detach"`` MLP policies were SB3's shared-features-extractor layout with separate MLPs (the
    extractor had no parameters, so ``"detach"`` detached nothing): they load as ``"shared_extractor"``. A ``"detach"``
    policy whose features extractor has parameters and that has a separate value MLP is no longer built: a
    ``ValueError`` says so. The auxiliary losses' ½ is not undone."""
    data, params, _ = load_from_zip_file(path, device=device, load_data=True)
    if isinstance(path, io.BufferedIOBase):
        path.seek(0)
    if data is None or "clip_per_network" in data:
        return {}
    overrides: dict[str, Any] = {"clip_per_network": False}
    policy_state = dict(params.get("policy", {}))  # type: ignore[arg-type]
    separate_value_mlp = any(key.startswith("mlp_extractor.value_net.") for key in policy_state)
    arch = data.get("arch")
    if arch in ("shared", "detach") and separate_value_mlp:
        if arch == "detach" and any(key.startswith("features_extractor.") for key in policy_state):
            raise ValueError(
                "this PPG model was saved by sb3-pgx 0.1 with arch='detach' (value MLP on detached extractor features), "
                "a layout this version no longer builds; load it with sb3-pgx 0.1 or retrain it"
            )
        overrides["arch"] = "shared_extractor"
        overrides["policy_kwargs"] = {**data.get("policy_kwargs", {}), "arch": "shared_extractor"}
    warnings.warn(f"PPG: loading a model saved by sb3-pgx 0.1; kept its behaviour with {overrides}")
    return overrides
