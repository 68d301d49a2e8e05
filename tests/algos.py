"""The algorithms under the shared SB3-contract tests, each with a small, fast configuration.

Later issues add their algorithms here; every test in ``test_contract.py`` then covers them.
"""

from __future__ import annotations

import inspect
from typing import Any

import torch as th

from sb3_pgx import ACKTR, NPG, PPG, VPG, AdaptiveKLPPO, KFoldNPG, KFoldPPO, KFoldTRPO

#: name -> (class, keyword arguments for a quick run on the toy environments)
ALGO_CASES: dict[str, tuple[type, dict[str, Any]]] = {
    "ppg": (PPG, dict(n_steps=32, batch_size=16, n_epochs=2, n_value_epochs=2, n_policy_iterations=2, n_aux_epochs=2)),
    "npg": (NPG, dict(n_steps=32, batch_size=16, n_critic_updates=2, cg_max_steps=5)),
    "vpg": (VPG, dict(n_steps=32, batch_size=16, n_critic_updates=2)),
    "ppo_kl": (AdaptiveKLPPO, dict(n_steps=32, batch_size=16, n_epochs=2)),
    "ppo_kl_clip": (AdaptiveKLPPO, dict(n_steps=32, batch_size=16, n_epochs=2, clip_range=0.2)),
    "ppo_kfold": (KFoldPPO, dict(n_steps=32, batch_size=16, n_epochs=2, n_folds=2, n_baseline_epochs=2)),
    "trpo_kfold": (
        KFoldTRPO,
        dict(n_steps=32, batch_size=16, n_critic_updates=2, n_folds=2, fold_aggregation="parameters", n_baseline_epochs=2),
    ),
    "acktr": (ACKTR, dict(n_steps=32)),
    "npg_kfold": (KFoldNPG, dict(n_steps=32, batch_size=16, n_critic_updates=2, n_folds=3, n_baseline_epochs=2)),
    # the other aggregation method of each K-fold class
    "ppo_kfold_m1": (
        KFoldPPO,
        dict(n_steps=32, batch_size=16, n_epochs=2, n_folds=2, fold_aggregation="parameters", n_baseline_epochs=2),
    ),
    "trpo_kfold_m2": (KFoldTRPO, dict(n_steps=32, batch_size=16, n_critic_updates=2, n_folds=2, n_baseline_epochs=2)),
    "npg_kfold_m1": (
        KFoldNPG,
        dict(n_steps=32, batch_size=16, n_critic_updates=2, n_folds=3, fold_aggregation="parameters", n_baseline_epochs=2),
    ),
}


# ---------------------------------------------------------------------------------------------- bad configurations
#: one name per algorithm class (its first entry in ALGO_CASES): the bad-configuration rows are per class
def _first_name_per_class() -> dict[str, type]:
    names: dict[type, str] = {}
    for name, (algo_class, _) in ALGO_CASES.items():
        names.setdefault(algo_class, name)
    return {name: algo_class for algo_class, name in names.items()}


CLASS_NAMES: dict[str, type] = _first_name_per_class()

#: the valid configuration each bad-configuration row changes (on "CartPole-v1", one env: a rollout of 64 samples);
#: ``batch_size`` only for the classes that take it
BAD_CONFIGURATION_BASE: dict[str, Any] = dict(n_steps=64, batch_size=32)
ROLLOUT_SIZE = BAD_CONFIGURATION_BASE["n_steps"]  # one env


def takes_keyword(algo_class: type, keyword: str) -> bool:
    """Whether ``algo_class(...)`` accepts ``keyword``: along the MRO until an ``__init__`` without ``**kwargs``."""
    for klass in algo_class.__mro__:
        if "__init__" not in vars(klass):
            continue
        parameters = inspect.signature(klass.__init__).parameters
        if keyword in parameters:
            return True
        if not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values()):
            return False
    return False


def bad_configuration_kwargs(name: str, bad: dict[str, Any]) -> dict[str, Any]:
    """The keyword arguments of one row: the base configuration (what the class takes) with the row's changes."""
    algo_class = CLASS_NAMES[name]
    base = {key: value for key, value in BAD_CONFIGURATION_BASE.items() if takes_keyword(algo_class, key)}
    return {**base, **bad}


#: (keyword, bad keyword arguments, expected exception); every class that takes the keyword gets the row
COMMON_BAD_CONFIGURATIONS: list[tuple[str, dict[str, Any], type[Exception]]] = [
    ("gamma", dict(gamma=1.5), ValueError),
    ("gae_lambda", dict(gae_lambda=-0.1), ValueError),
    ("n_steps", dict(n_steps=0), ValueError),
    ("n_steps", dict(n_steps="8"), TypeError),
    ("n_steps", dict(n_steps=8.0), TypeError),
    ("learning_rate", dict(learning_rate=-1.0), ValueError),
    ("ent_coef", dict(ent_coef=-0.1), ValueError),
    ("vf_coef", dict(vf_coef=-1.0), ValueError),
    ("batch_size", dict(batch_size=ROLLOUT_SIZE + 1), ValueError),  # one sample more than a rollout
]


#: (class name, row id) -> why that common row does not apply: KFoldPPO and KFoldTRPO keep their base algorithm's
#: meaning of a minibatch larger than the rollout (SB3's PPO and sb3-contrib's TRPO then use the whole rollout)
COMMON_ROW_EXCEPTIONS: dict[tuple[str, str], str] = {
    ("ppo_kfold", "batch_size=65"): "SB3's PPO accepts a minibatch larger than the rollout",
    ("trpo_kfold", "batch_size=65"): "sb3-contrib's TRPO accepts a minibatch larger than the rollout",
}


def row_id(kwargs: dict[str, Any]) -> str:
    return ",".join(f"{key}={value!r}" for key, value in kwargs.items())


def _common_rows() -> list[tuple[str, dict[str, Any], type[Exception], str]]:
    rows = []
    for name, algo_class in CLASS_NAMES.items():
        for keyword, bad, expected in COMMON_BAD_CONFIGURATIONS:
            if takes_keyword(algo_class, keyword) and (name, row_id(bad)) not in COMMON_ROW_EXCEPTIONS:
                rows.append((name, bad, expected, keyword))
    return rows


#: the keywords of each class outside the common rows: (class name, bad keyword arguments, exception, parameter)
SPECIFIC_BAD_CONFIGURATIONS: list[tuple[str, dict[str, Any], type[Exception], str]] = [
    # PPG
    ("ppg", dict(n_policy_iterations=0), ValueError, "n_policy_iterations"),
    ("ppg", dict(n_epochs=-1), ValueError, "n_epochs"),
    ("ppg", dict(n_value_epochs=-1), ValueError, "n_value_epochs"),
    ("ppg", dict(n_aux_epochs=-2), ValueError, "n_aux_epochs"),
    ("ppg", dict(n_aux_epochs=2.5), TypeError, "n_aux_epochs"),
    ("ppg", dict(beta_clone=-0.1), ValueError, "beta_clone"),
    ("ppg", dict(batch_size=1000), ValueError, "batch_size"),
    ("ppg", dict(aux_batch_size=10_000, n_policy_iterations=2), ValueError, "aux_batch_size"),
    ("ppg", dict(aux_batch_size=0), ValueError, "aux_batch_size"),
    ("ppg", dict(arch="tower"), ValueError, "arch"),
    ("ppg", dict(clip_range=-0.2), ValueError, "clip_range"),
    ("ppg", dict(target_kl=0.0), ValueError, "target_kl"),
    ("ppg", dict(aux_learning_rate=-1.0), ValueError, "aux_learning_rate"),
    ("ppg", dict(arch="dual", policy_kwargs=dict(arch="shared")), ValueError, "arch"),
    ("ppg", dict(arch="dual", policy_kwargs=dict(share_features_extractor=True)), ValueError, "share_features_extractor"),
    ("ppg", dict(arch="shared", policy_kwargs=dict(net_arch=dict(pi=[64], vf=[32]))), ValueError, "net_arch"),
    ("ppg", dict(max_grad_norm=0.0), ValueError, "max_grad_norm"),
    ("ppg", dict(clip_per_network="yes"), TypeError, "clip_per_network"),
    # NPG
    ("npg", dict(target_kl=0.0), ValueError, "target_kl"),
    ("npg", dict(target_kl=-1.0), ValueError, "target_kl"),
    ("npg", dict(cg_max_steps=0), ValueError, "cg_max_steps"),
    ("npg", dict(cg_damping=-0.1), ValueError, "cg_damping"),
    ("npg", dict(n_critic_updates=-1), ValueError, "n_critic_updates"),
    ("npg", dict(sub_sampling_factor=0), ValueError, "sub_sampling_factor"),
    ("npg", dict(step_mode="linesearch"), ValueError, "step_mode"),
    ("npg", dict(step_size=0.0), ValueError, "step_size"),
    ("npg", dict(batch_size=10_000), ValueError, "batch_size"),
    ("npg", dict(gae_lambda=1.5), ValueError, "gae_lambda"),
    ("npg", dict(reject_bad_steps="yes"), TypeError, "reject_bad_steps"),
    # VPG
    ("vpg", dict(learning_rate=0.0), ValueError, "learning_rate"),
    ("vpg", dict(vf_learning_rate=-1e-3), ValueError, "vf_learning_rate"),
    ("vpg", dict(n_critic_updates=-1), ValueError, "n_critic_updates"),
    ("vpg", dict(batch_size=0), ValueError, "batch_size"),
    ("vpg", dict(batch_size=10_000), ValueError, "batch_size"),
    ("vpg", dict(gamma=1.1), ValueError, "gamma"),
    # AdaptiveKLPPO
    ("ppo_kl", dict(kl_target=0.0), ValueError, "kl_target"),
    ("ppo_kl", dict(kl_target=-0.01), ValueError, "kl_target"),
    ("ppo_kl", dict(kl_tolerance=1.0), ValueError, "kl_tolerance"),
    ("ppo_kl", dict(kl_adapt_rate=0.5), ValueError, "kl_adapt_rate"),
    ("ppo_kl", dict(kl_coef_bounds=(1.0, 0.1)), ValueError, "kl_coef_bounds"),
    ("ppo_kl", dict(kl_coef_bounds=()), ValueError, "kl_coef_bounds"),
    ("ppo_kl", dict(kl_coef=-1.0), ValueError, "kl_coef"),
    ("ppo_kl", dict(kl_coef=10.0, kl_coef_bounds=(0.1, 1.0)), ValueError, "kl_coef"),
    ("ppo_kl", dict(clip_range=-0.1), ValueError, "clip_range"),
    ("ppo_kl", dict(n_epochs=0), ValueError, "n_epochs"),
    # ACKTR
    ("acktr", dict(kfac_damping=0.0), ValueError, "kfac_damping"),
    ("acktr", dict(stats_decay=1.0), ValueError, "stats_decay"),
    ("acktr", dict(kfac_update_freq=0), ValueError, "kfac_update_freq"),
    ("acktr", dict(kl_clip=-1.0), ValueError, "kl_clip"),
    ("acktr", dict(momentum=1.5), ValueError, "momentum"),
    ("acktr", dict(learning_rate=0.0), ValueError, "learning_rate"),
    # optimiser keywords the trust region does not model; SGD's momentum belongs to ACKTR's own `momentum`
    ("acktr", dict(policy_kwargs=dict(optimizer_kwargs=dict(momentum=0.5))), ValueError, "optimizer_kwargs"),
    (
        "acktr",
        dict(policy_kwargs=dict(optimizer_class=th.optim.SGD, optimizer_kwargs=dict(momentum=0.9, nesterov=True))),
        ValueError,
        "optimizer_kwargs",
    ),
    (
        "acktr",
        dict(policy_kwargs=dict(optimizer_class=th.optim.SGD, optimizer_kwargs=dict(momentum=0.9, weight_decay=1e-4))),
        ValueError,
        "optimizer_kwargs",
    ),
    # the K-fold keywords, for each K-fold class
    *(
        (name, bad, ValueError, parameter)
        for name in ("ppo_kfold", "trpo_kfold", "npg_kfold")
        for bad, parameter in [
            (dict(n_folds=0), "n_folds"),
            (dict(fold_aggregation="median"), "fold_aggregation"),
            (dict(n_baseline_epochs=-1), "n_baseline_epochs"),
            (dict(baseline_learning_rate=0.0), "baseline_learning_rate"),
            (dict(baseline_net_arch=[32, 0]), "baseline_net_arch"),
            (dict(baseline_batch_size=0), "baseline_batch_size"),
            (dict(baseline_net_arch=5), "baseline_net_arch"),
            (dict(n_folds=ROLLOUT_SIZE + 1), "n_folds"),  # more folds than the rollout's 64 steps
        ]
    ),
    ("npg_kfold", dict(baseline_learning_rate="fast"), TypeError, "baseline_learning_rate"),
]

#: every bad configuration: (class name, bad keyword arguments, expected exception, parameter named in the message)
BAD_CONFIGURATIONS: list[tuple[str, dict[str, Any], type[Exception], str]] = [*_common_rows(), *SPECIFIC_BAD_CONFIGURATIONS]

# ------------------------------------------------------------------------------------------------ learning checks
#: (name, class, env id, n_envs, constructor keyword arguments, timesteps, threshold on the mean of 10 evaluation
#: episodes); the vectorised env is seeded with the model's ``seed``
LEARNING_CHECKS: list[tuple[str, type, str, int, dict[str, Any], int, float]] = [
    (
        "ppg",
        PPG,
        "CartPole-v1",
        8,
        dict(
            n_steps=32,
            batch_size=256,
            n_epochs=20,
            n_value_epochs=20,
            gamma=0.98,
            gae_lambda=0.8,
            learning_rate=1e-3,
            n_policy_iterations=4,
            aux_batch_size=256,
            seed=0,
        ),
        50_000,
        300,
    ),
    (
        "ppo_kl",
        AdaptiveKLPPO,
        "CartPole-v1",
        8,
        dict(n_steps=32, batch_size=256, n_epochs=20, gamma=0.98, gae_lambda=0.8, learning_rate=1e-3, kl_target=0.01, seed=0),
        50_000,
        300,
    ),
    ("vpg", VPG, "CartPole-v1", 4, dict(n_steps=256, batch_size=128, learning_rate=3e-3, seed=0), 60_000, 300),
    ("npg", NPG, "CartPole-v1", 4, dict(n_steps=512, batch_size=128, target_kl=0.02, seed=0), 60_000, 300),
    # 60k-step returns for seeds 0/1/2: 202/363/500 (random play: about 22): a threshold every seed meets, not the
    # best seed's
    ("acktr", ACKTR, "CartPole-v1", 8, dict(kl_clip=0.003, seed=0), 60_000, 150),
    (
        "ppo_kfold",
        KFoldPPO,
        "CartPole-v1",
        4,
        dict(n_folds=2, n_steps=256, batch_size=64, n_epochs=10, learning_rate=1e-3, seed=0),
        60_000,
        300,
    ),
    ("trpo_kfold", KFoldTRPO, "CartPole-v1", 4, dict(n_folds=2, n_steps=512, batch_size=128, seed=0), 60_000, 300),
    (
        "npg_kfold",
        KFoldNPG,
        "CartPole-v1",
        4,
        dict(n_folds=2, n_steps=512, batch_size=128, target_kl=0.02, seed=0),
        60_000,
        300,
    ),
]
