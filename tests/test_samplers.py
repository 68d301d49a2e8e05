"""Every Optuna sampler gives configurations its class accepts; trials reload through the converters."""

from __future__ import annotations

import optuna
import pytest
from stable_baselines3.common.env_util import make_vec_env

from sb3_pgx.samplers import SAMPLERS, zoo_sampler
from sb3_pgx.zoo import ZOO_ALGOS

optuna.logging.set_verbosity(optuna.logging.WARNING)


def test_every_algorithm_has_a_sampler():
    assert set(SAMPLERS) == set(ZOO_ALGOS)


@pytest.mark.parametrize("algo", sorted(SAMPLERS))
@pytest.mark.parametrize(("env_id", "n_envs"), [("CartPole-v1", 1), ("Pendulum-v1", 4)])
def test_sampled_configurations_are_valid(algo, env_id, n_envs):
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    sample = zoo_sampler(algo)
    env = make_vec_env(env_id, n_envs=n_envs)
    for _ in range(25):
        trial = study.ask()
        kwargs = sample(trial, 1, n_envs, {})
        ZOO_ALGOS[algo]("MlpPolicy", env, **kwargs)  # constructs (and validates) without error
        # what --trial-id reloads is the same configuration
        assert SAMPLERS[algo][1](trial.params) == kwargs
        study.tell(trial, 0.0)


def test_register_algorithms_fills_zoo_tuning_registries():
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER

    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    for key in ZOO_ALGOS:
        assert key in HYPERPARAMS_SAMPLER and key in HYPERPARAMS_CONVERTER
    assert "ppo" in HYPERPARAMS_SAMPLER  # the zoo's own are untouched
