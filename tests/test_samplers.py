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
    n_actions = env.action_space.shape[0] if env_id == "Pendulum-v1" else 0  # what rl-zoo3 passes
    for _ in range(25):
        trial = study.ask()
        kwargs = sample(trial, n_actions, n_envs, {})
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


def test_kl_ranges_follow_each_keyword_meaning():
    """TRPO bounds the KL averaged over action dimensions, NPG the KL summed over them: NPG's range scales with the
    action dimension that rl-zoo3 passes as n_actions, TRPO's does not."""
    from sb3_pgx.samplers import KL_PER_DIMENSION

    low, high = KL_PER_DIMENSION
    for algo, scale in [("trpo_kfold", 1), ("npg", 6), ("npg_kfold", 6)]:
        study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
        values = []
        for _ in range(40):
            trial = study.ask()
            values.append(zoo_sampler(algo)(trial, 6, 1, {})["target_kl"])
            study.tell(trial, 0.0)
        assert low * scale <= min(values) and max(values) <= high * scale, algo
        assert max(values) > high * scale / 3, algo  # the draws spread over the range, not only its low end


def test_ppo_kl_trials_stored_with_the_old_parameter_name_still_convert():
    from sb3_pgx.samplers import convert_ppo_kl

    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    trial = study.ask()
    params = zoo_sampler("ppo_kl")(trial, 0, 1, {})
    raw = {key: value for key, value in trial.params.items() if key != "surrogate"}
    assert convert_ppo_kl({**raw, "kl_clip": "none"})["clip_range"] is None
    assert convert_ppo_kl({**raw, "kl_clip": "clip"})["clip_range"] == raw["clip_range"]
    assert convert_ppo_kl(trial.params) == params


@pytest.mark.parametrize(("action", "expected"), [("multidiscrete", 2), ("multibinary", 3), ("box", 2), ("discrete", 1)])
def test_command_line_tells_the_samplers_the_kl_terms(action, expected):
    """rl-zoo3 passes n_actions only for Box spaces; our command line counts the KL terms of the others, and NPG's
    target_kl range follows."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from sb3_pgx.cli import TrainingRun, experiment_manager_class
    from sb3_pgx.samplers import KL_PER_DIMENSION
    from tests.envs import ACTION_SPACES, ToyEnv

    manager_class = experiment_manager_class(TrainingRun(optimizing=True))
    manager = manager_class.__new__(manager_class)  # only the action-space hook is exercised
    manager.n_actions = 0
    env = DummyVecEnv([lambda: ToyEnv(ACTION_SPACES[action])])
    assert manager._preprocess_action_noise({}, {}, env) == {}
    assert manager.n_actions == expected
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    draws = []
    for _ in range(30):
        trial = study.ask()
        draws.append(zoo_sampler("npg")(trial, manager.n_actions, 1, {})["target_kl"])
        study.tell(trial, 0.0)
    low, high = KL_PER_DIMENSION
    assert low * expected <= min(draws) and max(draws) <= high * expected
    assert expected == 1 or max(draws) > high  # more than one term: the range reaches past one term's


@pytest.mark.parametrize("algo", ["ppg", "ppo_kl", "ppo_kfold"])
def test_variants_of_ppo_search_ppos_own_space(algo):
    """A tuning of PPO and of a variant of it at equal trial budgets compares like with like: the variant's search
    space holds rl-zoo3's PPO space, the same names with the same distributions."""
    from rl_zoo3.hyperparams_opt import sample_ppo_params

    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    ppo, variant = study.ask(), study.ask()
    sample_ppo_params(ppo, 0, 1, {})
    zoo_sampler(algo)(variant, 0, 1, {})
    assert ppo.distributions and set(ppo.distributions) < set(variant.distributions)
    for name, distribution in ppo.distributions.items():
        assert variant.distributions[name] == distribution, name


@pytest.mark.parametrize("algo", ["ppg", "ppo_kl", "ppo_kfold"])
def test_the_same_draws_give_ppos_minibatch(algo):
    """A minibatch larger than the rollout is the whole rollout for SB3's PPO (it warns); ours refuse one, so the
    samplers bound it by the rollout, n_steps * n_envs, and the same draws give PPO's minibatch — on reload too."""
    from rl_zoo3.hyperparams_opt import sample_ppo_params

    draws = {"n_steps_pow": 5, "batch_size_pow": 10, "n_epochs": 5, "clip_range": 0.2, "net_arch": "small"}
    draws |= {"one_minus_gamma": 0.01, "one_minus_gae_lambda": 0.05, "learning_rate": 3e-4, "ent_coef": 0.01}
    draws |= {"max_grad_norm": 0.5, "activation_fn": "tanh", "n_envs": 8, "n_value_epochs": 1, "n_policy_iterations": 2}
    draws |= {"n_aux_epochs": 2, "beta_clone": 1.0, "aux_batch_size_pow": 11, "arch": "dual", "kl_target": 0.01}
    draws |= {"surrogate": "penalty_and_clip", "n_folds": 2, "fold_aggregation": "gradient", "n_baseline_epochs": 5}
    ppo = sample_ppo_params(optuna.trial.FixedTrial(draws), 0, 8, {})
    variant = zoo_sampler(algo)(optuna.trial.FixedTrial(draws), 0, 8, {})
    rollout = 2**5 * 8
    assert (ppo["n_steps"], ppo["batch_size"]) == (32, 1024) and variant["batch_size"] == rollout  # PPO's effective one
    assert SAMPLERS[algo][1](draws) == variant
    if algo == "ppg":
        assert variant["aux_batch_size"] == 2 * rollout  # the auxiliary buffer: 2 policy iterations of rollouts
    old = {key: value for key, value in draws.items() if key != "n_envs"}  # a trial stored before n_envs was
    assert SAMPLERS[algo][1](old)["batch_size"] == 32


def test_ppg_tunes_its_network_layout():
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=2))
    drawn = set()
    for _ in range(30):
        trial = study.ask()
        kwargs = zoo_sampler("ppg")(trial, 0, 1, {})
        drawn.add(kwargs["arch"])
        study.tell(trial, 0.0)
    assert drawn == {"dual", "shared", "detach"}
    # a trial stored before the layout was tuned converts without one, so the entry's layout stays
    old = dict(trial.params)
    del old["arch"]
    assert "arch" not in SAMPLERS["ppg"][1](old)


def test_sampled_policy_kwargs_refine_the_entrys():
    from torch import nn

    from sb3_pgx.common.torch_layers import MinAtarCNN
    from sb3_pgx.samplers import refine_policy_kwargs

    sampled = {"n_steps": 64, "policy_kwargs": {"net_arch": [64], "activation_fn": nn.ReLU}}
    entry = {"features_extractor_class": MinAtarCNN, "net_arch": []}
    refined = refine_policy_kwargs(entry, sampled)
    assert refined["policy_kwargs"] == {"features_extractor_class": MinAtarCNN, "net_arch": [64], "activation_fn": nn.ReLU}
    assert refined["n_steps"] == 64 and entry == {"features_extractor_class": MinAtarCNN, "net_arch": []}
    assert refine_policy_kwargs(None, sampled) == sampled
    assert refine_policy_kwargs(entry, {"n_steps": 64}) == {"n_steps": 64}


def test_bounds_narrow_a_samplers_ranges_and_choices():
    """``--bound`` narrows rl-zoo3's own PPO sampler and ours alike: an integer and a float range, a categorical
    parameter's choices by a subset or by a number range; the stored distributions are the narrowed ones."""
    from rl_zoo3.hyperparams_opt import sample_ppo_params

    from sb3_pgx.samplers import SearchBound, bounded_sampler

    bounds = {"batch_size_pow": "5:7", "learning_rate": "1e-4:3e-4", "n_epochs": "5:10", "net_arch": "small,tiny"}
    parsed = {name: SearchBound.parse(text) for name, text in bounds.items()}
    assert [str(bound) for bound in parsed.values()] == ["5:7", "0.0001:0.0003", "5:10", "small,tiny"]
    for sample in (sample_ppo_params, zoo_sampler("ppg")):
        study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
        seen: dict[str, set] = {name: set() for name in bounds}
        for _ in range(40):
            trial = study.ask()
            bounded_sampler(sample, parsed)(trial, 0, 1, {})
            for name in bounds:
                seen[name].add(trial.params[name])
            study.tell(trial, 0.0)
        assert seen["batch_size_pow"] == {5, 6, 7} and seen["n_epochs"] == {5, 10}
        assert (
            seen["net_arch"] == {"small", "tiny"} and 1e-4 <= min(seen["learning_rate"]) < max(seen["learning_rate"]) <= 3e-4
        )
        assert trial.distributions["batch_size_pow"] == optuna.distributions.IntDistribution(5, 7)
        assert trial.distributions["n_epochs"] == optuna.distributions.CategoricalDistribution([5, 10])


@pytest.mark.parametrize(
    ("sampler", "bound", "message"),
    [
        ("ppg", "batch_sizepow=5:7", "draws no such parameter"),
        ("ppg", "batch_size_pow=11:12", "leaves nothing of the sampler's range"),
        ("ppg", "batch_size_pow=5.5:5.9", "holds none of the sampler's whole numbers 2 to 10"),
        ("ppg", "n_epochs=2:3", "leaves none of the sampler's choices"),
        ("ppg", "batch_size_pow=5,6", "draws it from a range"),
        ("ppg", "net_arch=small,huge", "'huge' is not one of the sampler's choices"),
        # rl-zoo3's DQN draws subsample_steps from 1 to min(train_freq, 8): the random draws find a train_freq below 5
        ("dqn", "subsample_steps=5:8", "leaves nothing of the sampler's range"),
    ],
)
def test_a_bound_that_does_not_fit_the_sampler_stops_before_a_study_starts(sampler, bound, message):
    from rl_zoo3.hyperparams_opt import sample_dqn_params

    from sb3_pgx.samplers import SearchBound, SearchBoundError, check_bounds

    sample = sample_dqn_params if sampler == "dqn" else zoo_sampler(sampler)
    name, _, text = bound.partition("=")
    with pytest.raises(SearchBoundError, match=message):
        check_bounds(sample, {name: SearchBound.parse(text)}, 1, 1, {"using_her_replay_buffer": False, "her_kwargs": {}})


def test_bounded_choices_read_python_words_and_number_ranges_skip_booleans():
    from sb3_pgx.samplers import SearchBound, bounded_sampler

    assert SearchBound.parse("normal,None,True").choices == ("normal", None, True)

    def sample(trial, n_actions, n_envs, additional_args):
        return {
            "noise": trial.suggest_categorical("noise", ["normal", None]),
            "x": trial.suggest_categorical("x", [0, 1, True]),
        }

    trial = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0)).ask()
    bounded_sampler(sample, {"noise": SearchBound.parse("None"), "x": SearchBound.parse("0:1")})(trial, 0, 1, {})
    assert trial.distributions["noise"].choices == (None,) and trial.distributions["x"].choices == (0, 1)


@pytest.mark.parametrize("text", ["", "5:", "a:b", "7:5"])
def test_a_bound_that_is_not_a_range_or_choices_is_a_value_error(text):
    from sb3_pgx.samplers import SearchBound

    with pytest.raises(ValueError):
        SearchBound.parse(text)
