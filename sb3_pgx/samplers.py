"""Optuna hyperparameter samplers (and their converters) for rl-zoo3's ``-optimize`` mode.

rl-zoo3 calls ``HYPERPARAMS_SAMPLER[algo](trial, n_actions, n_envs, additional_args)`` to get constructor keywords for
a trial, and ``HYPERPARAMS_CONVERTER[algo](trial.params)`` to rebuild them from a stored trial (``--trial-id``). Each
algorithm here has a function that draws the raw trial parameters and a converter that turns raw parameters into
keywords the class accepts (batch sizes are clamped so that every sampled configuration is valid).

Every suggest function takes the trial and ``n_actions``: what rl-zoo3 passes is the action dimension of a Box space
and 0 otherwise; our command line passes SB3's ``get_action_dim`` for the other spaces (1 for Discrete, the
sub-actions of a MultiDiscrete or MultiBinary space), and 0 is read as 1. KL keywords get the range of their own
meaning: sb3-contrib TRPO's ``target_kl`` bounds the KL *averaged* over action dimensions, NPG's the KL *summed*
over them, so NPG's range is TRPO's times that count.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import optuna
from rl_zoo3.hyperparams_opt import convert_onpolicy_params, sample_ppo_params

Params = dict[str, Any]
#: draws a trial's raw parameters; the second argument is rl-zoo3's ``n_actions``
Suggest = Callable[[optuna.Trial, int], None]


# ---------------------------------------------------------------------- shared parts
def _suggest_rollout(trial: optuna.Trial, n_actions: int = 0) -> None:
    """Rollout and network parameters every on-policy sampler shares (rl-zoo3's names and ranges)."""
    trial.suggest_int("n_steps_pow", 5, 11)
    trial.suggest_int("batch_size_pow", 5, 9)
    trial.suggest_float("one_minus_gamma", 0.0001, 0.03, log=True)
    trial.suggest_float("one_minus_gae_lambda", 0.0001, 0.1, log=True)
    trial.suggest_float("learning_rate", 1e-5, 3e-3, log=True)
    trial.suggest_categorical("net_arch", ["tiny", "small", "medium"])
    trial.suggest_categorical("activation_fn", ["tanh", "relu"])


def _suggest_ppo(trial: optuna.Trial, n_actions: int = 0) -> None:
    # rl-zoo3's PPO sampler itself, so that a variant of PPO (PPG, AdaptiveKLPPO, K-fold PPO) searches PPO's own
    # space plus its keys and a tuning of both at equal trial budgets compares like with like
    sample_ppo_params(trial, n_actions, 1, {})


#: range of a KL bound per action dimension (sb3-contrib TRPO's ``target_kl``, KL averaged over action dimensions)
KL_PER_DIMENSION = (0.002, 0.05)


def _suggest_trpo(trial: optuna.Trial, n_actions: int = 0) -> None:
    _suggest_rollout(trial)
    trial.suggest_int("n_critic_updates", 5, 30)
    trial.suggest_int("cg_max_steps", 5, 25)
    trial.suggest_float("target_kl", *KL_PER_DIMENSION, log=True)


def _suggest_npg(trial: optuna.Trial, n_actions: int = 0) -> None:
    # NPG's target_kl is δ of the KL summed over action dimensions: the per-dimension range times the dimension
    _suggest_rollout(trial)
    trial.suggest_int("n_critic_updates", 5, 30)
    trial.suggest_int("cg_max_steps", 5, 25)
    dims = max(n_actions, 1)
    trial.suggest_float("target_kl", KL_PER_DIMENSION[0] * dims, KL_PER_DIMENSION[1] * dims, log=True)


def _rollout_size(params: Params, kwargs: Params) -> int:
    """Samples per rollout, ``n_steps * n_envs`` (trials stored before ``n_envs`` was recorded assume one env)."""
    return kwargs["n_steps"] * params.get("n_envs", 1)


def _convert_rollout(params: Params, keys: tuple[str, ...]) -> Params:
    """rl-zoo3's on-policy conversion of the shared part, then a batch size no larger than a rollout."""
    shared = ("n_steps_pow", "batch_size_pow", "one_minus_gamma", "one_minus_gae_lambda", "learning_rate", "net_arch")
    kwargs = convert_onpolicy_params({k: params[k] for k in (*shared, "activation_fn")})
    # a minibatch no larger than the rollout: what SB3's PPO makes of a larger one (it warns and takes the whole
    # rollout), which our classes refuse
    kwargs["batch_size"] = min(kwargs["batch_size"], _rollout_size(params, kwargs))
    kwargs.update({k: params[k] for k in keys})
    return kwargs


PPO_KEYS = ("ent_coef", "clip_range", "n_epochs", "max_grad_norm")
TRPO_KEYS = ("n_critic_updates", "cg_max_steps", "target_kl")


# ---------------------------------------------------------------------- per algorithm
def suggest_ppg(trial: optuna.Trial, n_actions: int = 0) -> None:
    _suggest_ppo(trial)
    trial.suggest_categorical("n_value_epochs", [1, 2, 4, 10])
    trial.suggest_categorical("n_policy_iterations", [1, 2, 4, 8, 16])
    trial.suggest_categorical("n_aux_epochs", [2, 4, 6, 9])
    trial.suggest_float("beta_clone", 0.1, 10.0, log=True)
    trial.suggest_int("aux_batch_size_pow", 6, 11)
    # the layout of the policy and value networks (PPG's "dual" separate networks, "shared" one network with an
    # auxiliary value head, "detach" that network with the value head on detached features)
    trial.suggest_categorical("arch", ["dual", "shared", "detach"])


def convert_ppg(params: Params) -> Params:
    kwargs = _convert_rollout(params, (*PPO_KEYS, "n_value_epochs", "n_policy_iterations", "n_aux_epochs", "beta_clone"))
    aux_buffer = _rollout_size(params, kwargs) * kwargs["n_policy_iterations"]
    kwargs["aux_batch_size"] = min(2 ** params["aux_batch_size_pow"], aux_buffer)
    if "arch" in params:  # (trials stored before the sampler tuned it: the entry's arch stays)
        kwargs["arch"] = params["arch"]
    return kwargs


def suggest_ppo_kl(trial: optuna.Trial, n_actions: int = 0) -> None:
    _suggest_ppo(trial)
    # kl_target: the KL(π_old ‖ π) summed over action dimensions that β tracks
    trial.suggest_float("kl_target", 0.001, 0.05, log=True)
    trial.suggest_categorical("surrogate", ["penalty", "penalty_and_clip"])


def convert_ppo_kl(params: Params) -> Params:
    kwargs = _convert_rollout(params, (*PPO_KEYS, "kl_target"))
    # (trials stored by sb3-pgx 0.1 name the choice kl_clip: "none" or "clip")
    surrogate = params.get("surrogate", "penalty" if params.get("kl_clip") == "none" else "penalty_and_clip")
    if surrogate == "penalty":
        kwargs["clip_range"] = None
    return kwargs


def convert_npg(params: Params) -> Params:
    return _convert_rollout(params, TRPO_KEYS)


def suggest_vpg(trial: optuna.Trial, n_actions: int = 0) -> None:
    _suggest_rollout(trial)
    trial.suggest_float("vf_learning_rate", 1e-4, 3e-3, log=True)
    trial.suggest_int("n_critic_updates", 1, 30)
    trial.suggest_float("ent_coef", 1e-8, 0.05, log=True)


def convert_vpg(params: Params) -> Params:
    return _convert_rollout(params, ("vf_learning_rate", "n_critic_updates", "ent_coef"))


def _with_folds(suggest: Suggest) -> Suggest:
    def suggest_kfold(trial: optuna.Trial, n_actions: int = 0) -> None:
        suggest(trial, n_actions)
        trial.suggest_categorical("n_folds", [1, 2, 4])
        trial.suggest_categorical("fold_aggregation", ["gradient", "parameters"])
        trial.suggest_int("n_baseline_epochs", 1, 20)

    return suggest_kfold


def _convert_folds(convert: Callable[[Params], Params]) -> Callable[[Params], Params]:
    def convert_kfold(params: Params) -> Params:
        kwargs = convert(params)
        kwargs.update({k: params[k] for k in ("n_folds", "fold_aggregation", "n_baseline_epochs")})
        return kwargs

    return convert_kfold


def convert_ppo(params: Params) -> Params:
    return _convert_rollout(params, PPO_KEYS)


def suggest_acktr(trial: optuna.Trial, n_actions: int = 0) -> None:
    trial.suggest_int("n_steps_pow", 3, 8)
    trial.suggest_float("one_minus_gamma", 0.0001, 0.03, log=True)
    trial.suggest_float("one_minus_gae_lambda", 0.0001, 0.1, log=True)
    trial.suggest_float("learning_rate", 0.01, 1.0, log=True)
    # kl_clip: bound of the step's quadratic-model KL, summed over action dimensions
    trial.suggest_float("kl_clip", 1e-4, 1e-2, log=True)
    trial.suggest_float("kfac_damping", 1e-3, 1e-1, log=True)
    trial.suggest_float("ent_coef", 1e-8, 0.05, log=True)
    trial.suggest_categorical("net_arch", ["tiny", "small", "medium"])
    trial.suggest_categorical("activation_fn", ["tanh", "relu"])


def convert_acktr(params: Params) -> Params:
    raw = {**params, "batch_size_pow": params["n_steps_pow"]}  # ACKTR has no minibatches
    kwargs = _convert_rollout(raw, ("kl_clip", "kfac_damping", "ent_coef"))
    del kwargs["batch_size"]
    return kwargs


def refine_policy_kwargs(entry: dict[str, Any] | None, keywords: Params) -> Params:
    """A trial's keywords to apply over a hyperparameter entry: the ``policy_kwargs`` the sampler drew (``net_arch``,
    ``activation_fn``) update the entry's ``policy_kwargs`` instead of replacing them, so that what the sampler does
    not tune — a features extractor such as ``MinAtarCNN``, ``log_std_init`` — stays the entry's."""
    if not entry or "policy_kwargs" not in keywords:
        return keywords
    return {**keywords, "policy_kwargs": {**entry, **keywords["policy_kwargs"]}}


class SearchBoundError(ValueError):
    """A ``--bound`` that does not fit the sampler: on a parameter it does not draw, or leaving nothing of its range."""


@dataclass(frozen=True)
class SearchBound:
    """A narrower range for one parameter a sampler draws: ``low``-``high`` (a number range, which also keeps the
    numeric choices of a categorical parameter within it) or ``choices`` (a subset of a categorical parameter's)."""

    low: float = -math.inf
    high: float = math.inf
    choices: tuple[Any, ...] | None = None

    @classmethod
    def parse(cls, text: str) -> SearchBound:
        """``"LOW:HIGH"`` or ``"A,B,..."`` (each choice read as an int, a float, ``None``, ``True``, ``False`` or else
        a string)."""
        if ":" in text:
            low, _, high = text.partition(":")
            try:
                bound = cls(low=float(low), high=float(high))
            except ValueError:
                raise ValueError(f"{text!r} is not LOW:HIGH with two numbers") from None
            if bound.low > bound.high:
                raise ValueError(f"{text!r}: LOW is above HIGH")
            return bound
        choices = tuple(_choice(item.strip()) for item in text.split(",") if item.strip())
        if not choices:
            raise ValueError(f"{text!r} is neither LOW:HIGH nor a list of choices A,B,...")
        return cls(choices=choices)

    def __str__(self) -> str:
        if self.choices is not None:
            return ",".join(str(choice) for choice in self.choices)
        return f"{_number_text(self.low)}:{_number_text(self.high)}"


def _choice(text: str) -> Any:
    if text in ("None", "True", "False"):
        return {"None": None, "True": True, "False": False}[text]
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _number_text(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else str(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _on_grid(narrowed: tuple[float, float], low: Any, step: Any) -> tuple[Any, Any]:
    """The first and last point of the sampler's grid ``low + k * step`` inside ``narrowed`` (first > last: none)."""
    return low + math.ceil((narrowed[0] - low) / step) * step, low + math.floor((narrowed[1] - low) / step) * step


class BoundedTrial:
    """An Optuna trial whose ``suggest_*`` draw the named parameters from narrower ranges, so that an existing
    sampler (rl-zoo3's own included) searches a part of its space without being rewritten. Everything else is the
    trial's."""

    def __init__(self, trial: optuna.Trial, bounds: Mapping[str, SearchBound]) -> None:
        self._trial = trial
        self._bounds = bounds

    def __getattr__(self, name: str) -> Any:
        return getattr(self._trial, name)

    def _range(self, name: str, low: float, high: float) -> tuple[float, float]:
        bound = self._bounds.get(name)
        if bound is None:
            return low, high
        if bound.choices is not None:
            raise SearchBoundError(f"--bound {name}: the sampler draws it from a range [{low}, {high}]; give LOW:HIGH")
        narrowed = max(low, bound.low), min(high, bound.high)
        if narrowed[0] > narrowed[1]:
            raise SearchBoundError(f"--bound {name}={bound} leaves nothing of the sampler's range [{low}, {high}]")
        return narrowed

    def suggest_int(self, name: str, low: int, high: int, step: int = 1, log: bool = False) -> int:
        first, last = _on_grid(self._range(name, low, high), low, step)
        if first > last:
            raise SearchBoundError(
                f"--bound {name}={self._bounds[name]} holds none of the sampler's whole numbers {low} to {high}"
            )
        return self._trial.suggest_int(name, first, last, step=step, log=log)

    def suggest_float(self, name: str, low: float, high: float, *, step: float | None = None, log: bool = False) -> float:
        narrowed = self._range(name, low, high)
        if step is not None and name in self._bounds:
            narrowed = _on_grid(narrowed, low, step)
        return self._trial.suggest_float(name, *narrowed, step=step, log=log)

    # (Optuna's older spellings, so that a bound cannot be bypassed through them)
    def suggest_uniform(self, name: str, low: float, high: float) -> float:
        return self.suggest_float(name, low, high)

    def suggest_loguniform(self, name: str, low: float, high: float) -> float:
        return self.suggest_float(name, low, high, log=True)

    def suggest_discrete_uniform(self, name: str, low: float, high: float, q: float) -> float:
        return self.suggest_float(name, low, high, step=q)

    def suggest_categorical(self, name: str, choices: Sequence[Any]) -> Any:
        bound = self._bounds.get(name)
        if bound is not None:
            if bound.choices is not None:
                if missing := [choice for choice in bound.choices if choice not in choices]:
                    raise SearchBoundError(
                        f"--bound {name}: {missing[0]!r} is not one of the sampler's choices {list(choices)}"
                    )
                kept = [choice for choice in choices if choice in bound.choices]
            else:
                kept = [c for c in choices if _is_number(c) and bound.low <= c <= bound.high]
            if not kept:
                raise SearchBoundError(f"--bound {name}={bound} leaves none of the sampler's choices {list(choices)}")
            choices = kept
        return self._trial.suggest_categorical(name, choices)


def bounded_sampler(sample: Callable[..., Params], bounds: Mapping[str, SearchBound]) -> Callable[..., Params]:
    """rl-zoo3's sampler ``sample`` drawing the parameters of ``bounds`` from their narrower ranges (a bound that
    leaves nothing of a range is a :class:`SearchBoundError`; :func:`check_bounds` finds most before a study starts)."""
    if not bounds:
        return sample

    def sample_bounded(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> Params:
        return sample(BoundedTrial(trial, bounds), n_actions, n_envs, additional_args)

    return sample_bounded


def offline_additional_args(using_her_replay_buffer: bool) -> dict[str, Any]:
    """The ``additional_args`` rl-zoo3's objective passes a sampler, for drawing it outside a study (its off-policy
    samplers read the HER flag; the HER keywords do not change what they draw)."""
    return {"using_her_replay_buffer": using_her_replay_buffer, "her_kwargs": {}}


def check_bounds(
    sample: Callable[..., Params],
    bounds: Mapping[str, SearchBound],
    n_actions: int,
    n_envs: int,
    additional_args: dict,
    draws: int = 16,
) -> None:
    """Draw ``sample`` with ``bounds`` on throwaway in-memory trials (random draws, so that parameters drawn only for
    some values of others show up), so that a bound that does not fit the sampler is a :class:`SearchBoundError`
    before any trial of the study starts: a bound on a parameter the sampler never drew (a misspelt name would
    otherwise tune the whole space) or one that leaves nothing of a range."""
    verbosity = optuna.logging.get_verbosity()
    optuna.logging.set_verbosity(optuna.logging.WARNING)  # (no "new study created in memory" line)
    try:
        study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    finally:
        optuna.logging.set_verbosity(verbosity)
    drawn: set[str] = set()
    bounded = bounded_sampler(sample, bounds)
    for _ in range(draws):
        trial = study.ask()
        bounded(trial, n_actions, n_envs, additional_args)
        drawn |= set(trial.params)
        study.tell(trial, 0.0)
    if unknown := sorted(set(bounds) - drawn):
        raise SearchBoundError(
            f"--bound {unknown[0]}: the sampler draws no such parameter (it draws {', '.join(sorted(drawn))})"
        )


def replay_trial(
    sample: Callable[..., Params],
    params: Mapping[str, Any],
    bounds: Mapping[str, SearchBound],
    n_actions: int,
    n_envs: int,
    additional_args: dict,
) -> tuple[dict[str, optuna.distributions.BaseDistribution], dict[str, Any]]:
    """The distributions ``sample`` (with ``bounds``) draws a trial's ``params`` from, and the user attributes it sets,
    found by replaying the sampler on those values: what Optuna needs to take back a trial known only by its
    parameters (a journal rebuilt from a record). ``ValueError`` if the sampler draws other parameters or a value lies
    outside its range today, since a study would then mix two search spaces."""
    fixed = optuna.trial.FixedTrial(dict(params))
    try:
        with warnings.catch_warnings():  # (FixedTrial's out-of-range warning: the check below says it once, as an error)
            warnings.simplefilter("ignore")
            bounded_sampler(sample, bounds)(fixed, n_actions, n_envs, additional_args)
    except ValueError as error:  # (FixedTrial's "suggested parameter not in params", or a bound's own error)
        raise ValueError(f"the sampler no longer draws these parameters: {error}") from None
    distributions = fixed.distributions
    if extra := sorted(set(params) - set(distributions)):
        raise ValueError(f"the sampler no longer draws {', '.join(extra)}")
    for name, distribution in distributions.items():
        if not distribution._contains(distribution.to_internal_repr(params[name])):
            raise ValueError(f"{name}={params[name]!r} lies outside the sampler's {distribution}")
    return distributions, fixed.user_attrs


#: zoo key -> (suggest raw parameters, convert raw parameters to keywords)
SAMPLERS: dict[str, tuple[Suggest, Callable[[Params], Params]]] = {
    "ppg": (suggest_ppg, convert_ppg),
    "npg": (_suggest_npg, convert_npg),
    "vpg": (suggest_vpg, convert_vpg),
    "ppo_kl": (suggest_ppo_kl, convert_ppo_kl),
    "ppo_kfold": (_with_folds(_suggest_ppo), _convert_folds(convert_ppo)),
    "trpo_kfold": (_with_folds(_suggest_trpo), _convert_folds(convert_npg)),
    "npg_kfold": (_with_folds(_suggest_npg), _convert_folds(convert_npg)),
    "acktr": (suggest_acktr, convert_acktr),
}


def zoo_sampler(algo: str) -> Callable[..., Params]:
    """The function rl-zoo3 calls for a trial: ``sampler(trial, n_actions, n_envs, additional_args)``."""
    suggest, convert = SAMPLERS[algo]

    def sample(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> Params:
        # the number of envs as a one-value parameter: the converter (which sees the trial's parameters only, also
        # with --trial-id) bounds the minibatch by the rollout with it
        trial.suggest_categorical("n_envs", [n_envs])
        suggest(trial, n_actions)
        return convert(trial.params)

    sample.__name__ = f"sample_{algo}_params"
    return sample
