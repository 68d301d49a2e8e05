"""Models built the way rl-zoo3's ``train`` builds them, for tests of hyperparameter files."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm


@contextmanager
def zoo_model(algo: str, env_id: str, conf: Path, folder: Path, **hyperparams: Any) -> Iterator[BaseAlgorithm]:
    """The model that rl-zoo3's ExperimentManager makes from entry ``env_id`` of ``conf`` (with ``hyperparams``
    overriding it, as ``--hyperparams`` does), without training; its env is closed on exit."""
    from rl_zoo3.exp_manager import ExperimentManager

    from sb3_pgx.zoo import register_algorithms  # importing sb3_pgx also registers the path-following envs

    register_algorithms()
    manager = ExperimentManager(
        argparse.Namespace(), algo, env_id, str(folder), config=str(conf), hyperparams=hyperparams or None, verbose=0, seed=0
    )
    model, _ = manager.setup_experiment()
    try:
        yield model
    finally:
        model.get_env().close()
