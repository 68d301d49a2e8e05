"""Registration of sb3-pgx algorithms into rl-zoo3's registries.

rl-zoo3 looks algorithms up in plain dictionaries (``rl_zoo3.ALGOS`` and, for tuning,
``rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER``/``HYPERPARAMS_CONVERTER``) when its ``train()``
and ``enjoy()`` run, so adding our keys before calling them is all that is needed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm

import sb3_pgx

#: rl-zoo3 key -> algorithm class, for every algorithm this package adds.
ZOO_ALGOS: dict[str, type[BaseAlgorithm]] = {
    "ppg": sb3_pgx.PPG,
    "npg": sb3_pgx.NPG,
    "vpg": sb3_pgx.VPG,
    "ppo_kl": sb3_pgx.AdaptiveKLPPO,
    "ppo_kfold": sb3_pgx.KFoldPPO,
    "trpo_kfold": sb3_pgx.KFoldTRPO,
    "npg_kfold": sb3_pgx.KFoldNPG,
    "acktr": sb3_pgx.ACKTR,
}


def register_algorithms() -> None:
    """Add our algorithms to rl-zoo3's ``ALGOS`` registry and their Optuna samplers to its tuning registries, and
    register the path-following (and, if installed, MinAtar) environments with gymnasium."""
    import rl_zoo3
    import rl_zoo3.hyperparams_opt
    import rl_zoo3.utils

    import sb3_pgx.envs  # noqa: F401  (registers PathFollowing-v0 and PathFollowingPID-v0)
    from sb3_pgx.samplers import SAMPLERS, zoo_sampler

    for key, algo_class in ZOO_ALGOS.items():
        rl_zoo3.ALGOS[key] = algo_class
        rl_zoo3.utils.ALGOS[key] = algo_class
    for key, (_, convert) in SAMPLERS.items():
        rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER[key] = zoo_sampler(key)
        rl_zoo3.hyperparams_opt.HYPERPARAMS_CONVERTER[key] = convert  # type: ignore[assignment]
    # rl-zoo3 evaluates a YAML entry's policy_kwargs string in the namespace of its exp_manager module: our
    # features extractors must be there for "dict(features_extractor_class=MinAtarCNN)" to work
    import rl_zoo3.exp_manager

    from sb3_pgx.common.torch_layers import MinAtarCNN

    rl_zoo3.exp_manager.MinAtarCNN = MinAtarCNN  # type: ignore[attr-defined]


def zoo_policy_kwargs(value: str | dict[str, Any] | None) -> dict[str, Any] | None:
    """A YAML entry's ``policy_kwargs`` as the dict rl-zoo3 makes of it: a string is evaluated in the namespace of
    rl-zoo3's ``exp_manager`` module, as the zoo does (``register_algorithms`` puts our features extractors there)."""
    if not isinstance(value, str):
        return value
    import rl_zoo3.exp_manager

    return eval(value, dict(vars(rl_zoo3.exp_manager)))  # the zoo's own evaluation of the same trusted YAML string


def hyperparams_dir() -> Path:
    """Folder holding the bundled zoo-format hyperparameter files.

    Inside an installed wheel they live in ``sb3_pgx/hyperparams``; in a source checkout (or an editable
    install) they are the top-level ``hyperparams/`` folder of the repository.
    """
    package_dir = Path(sb3_pgx.__file__).resolve().parent
    installed = package_dir / "hyperparams"
    if any(installed.glob("*.yml")):
        return installed
    return package_dir.parent / "hyperparams"


def bundled_hyperparams(algo: str) -> Path | None:
    """Path of our ``hyperparams/<algo>.yml`` if we ship one, else ``None``."""
    path = hyperparams_dir() / f"{algo}.yml"
    return path if path.is_file() else None
