"""The algorithms under the shared SB3-contract tests, each with a small, fast configuration.

Later issues add their algorithms here; every test in ``test_contract.py`` then covers them.
"""

from __future__ import annotations

from typing import Any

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
