"""Shared Optuna studies through rl-zoo3 (two worker processes, one storage) and reloading a stored trial.

Each worker is a real ``python -m sb3_pgx train -optimize`` process; both run at the same time against one journal
file or one SQLite database, and the study must end up with every trial of both. A stored trial then trains again
through ``--trial-id``, and the configuration rl-zoo3 saves must be the trial's (our converter's) keywords.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import optuna
import pytest
import yaml

from sb3_pgx.samplers import SAMPLERS

N_TRIALS_PER_WORKER = 2
# a CartPole trial of PPG in a few seconds: one env, one rollout, no pruning, one evaluation
TRIAL_ARGS = ["-n", "512", "--n-evaluations", "1", "--eval-episodes", "2", "-params", "n_envs:1"]
# seeds of the workers' random samplers whose first draws train fast (rl-zoo3's PPO space, which PPG's holds, goes
# down to minibatches of 4 for 20 epochs over 4096 steps): the tests check the plumbing, not the draws
WORKER_SEEDS = (32, 44)


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "sb3_pgx", "train", "--algo", "ppg", "--env", "CartPole-v1", *args]


def storage_url(kind: str, tmp_path: Path) -> str:
    return str(tmp_path / "study.log") if kind == "journal" else f"sqlite:///{tmp_path / 'study.db'}"


def load_study(url: str, name: str) -> optuna.Study:
    if url.endswith(".log"):
        storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(url))
        return optuna.load_study(study_name=name, storage=storage)
    return optuna.load_study(study_name=name, storage=url)


def run_workers(url: str, tmp_path: Path) -> list[subprocess.CompletedProcess]:
    workers = [
        subprocess.Popen(
            cli(
                "-optimize",
                "--n-trials",
                str(N_TRIALS_PER_WORKER),
                "--n-jobs",
                "1",
                "--sampler",
                "random",
                "--pruner",
                "none",
                "--storage",
                url,
                "--study-name",
                "shared",
                "--seed",
                str(seed),
                "--no-optim-plots",
                "-f",
                str(tmp_path / f"worker{seed}"),
                *TRIAL_ARGS,
            ),
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for seed in WORKER_SEEDS
    ]
    outputs = [worker.communicate(timeout=600)[0] for worker in workers]
    return [subprocess.CompletedProcess(w.args, w.returncode, out, "") for w, out in zip(workers, outputs)]


def retrain(url: str, trial_id: int, tmp_path: Path, *args: str) -> dict:
    """Train trial ``trial_id`` again (with more ``args``) and return the hyperparameters rl-zoo3 saved for the run."""
    folder = tmp_path / f"trial{trial_id}"
    done = subprocess.run(
        cli("--storage", url, "--study-name", "shared", "--trial-id", str(trial_id), "-f", str(folder), *TRIAL_ARGS, *args),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    (config,) = folder.glob("ppg/CartPole-v1_*/CartPole-v1/config.yml")
    return dict(yaml.unsafe_load(config.read_text()))


def assert_trial_config(saved: dict, trial: optuna.trial.FrozenTrial) -> None:
    expected = SAMPLERS["ppg"][1](trial.params)
    for key in ("n_steps", "batch_size", "gamma", "learning_rate", "beta_clone", "n_policy_iterations", "aux_batch_size"):
        assert saved[key] == pytest.approx(expected[key]), key


@pytest.mark.parametrize("kind", ["journal", "sqlite"])
def test_two_workers_fill_one_study_and_best_trial_reloads(kind, tmp_path):
    url = storage_url(kind, tmp_path)
    results = run_workers(url, tmp_path)
    for result in results:
        assert result.returncode == 0, result.stdout[-4000:]
        # each worker ran its own trials (Optuna logs every finished trial of the process)
        assert len(re.findall(r"Trial \d+ finished", result.stdout)) == N_TRIALS_PER_WORKER, result.stdout[-4000:]

    study = load_study(url, "shared")
    complete = study.get_trials(states=[optuna.trial.TrialState.COMPLETE])
    assert len(study.trials) == len(complete) == 2 * N_TRIALS_PER_WORKER
    assert sorted(t.number for t in complete) == list(range(2 * N_TRIALS_PER_WORKER))

    best = study.best_trial
    assert_trial_config(retrain(url, best.number, tmp_path), best)


def test_trial_zero_reloads_too(tmp_path):
    """rl-zoo3 alone skips ``--trial-id 0`` and trains the YAML defaults; our command line loads it."""
    url = storage_url("journal", tmp_path)
    study = optuna.create_study(
        study_name="shared",
        storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(url)),
        sampler=optuna.samplers.RandomSampler(seed=3),
        direction="maximize",
    )
    trial = study.ask()
    SAMPLERS["ppg"][0](trial)
    study.tell(trial, 1.0)
    frozen = study.trials[0]
    saved = retrain(url, 0, tmp_path)
    assert_trial_config(saved, frozen)
    defaults = yaml.safe_load((Path(__file__).parents[1] / "hyperparams" / "ppg.yml").read_text())["CartPole-v1"]
    assert (saved["n_steps"], saved["beta_clone"]) != (defaults["n_steps"], defaults.get("beta_clone", 1.0))


def test_trials_keep_the_entrys_policy_kwargs(tmp_path):
    """The sampler tunes ``net_arch`` and ``activation_fn``; the rest of the entry's ``policy_kwargs`` (here
    ``ortho_init``; for MinAtar its features extractor) stays, in the trials and when a trial is trained again."""
    from sb3_pgx import PPG

    defaults = yaml.safe_load((Path(__file__).parents[1] / "hyperparams" / "ppg.yml").read_text())["CartPole-v1"]
    conf = tmp_path / "ppg.yml"
    conf.write_text(yaml.safe_dump({"CartPole-v1": {**defaults, "policy_kwargs": "dict(ortho_init=False)"}}))
    url = storage_url("journal", tmp_path)
    tuned = subprocess.run(
        cli(
            *("-optimize", "--n-trials", "1", "--sampler", "random", "--pruner", "none", "--storage", url),
            *("--study-name", "shared", "--seed", "45", "--no-optim-plots", "--conf-file", str(conf)),
            *("--optimization-log-path", str(tmp_path / "trials"), "-f", str(tmp_path / "worker"), *TRIAL_ARGS),
        ),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert tuned.returncode == 0, tuned.stdout[-2000:] + tuned.stderr[-3000:]
    trial = load_study(url, "shared").trials[0]
    expected = SAMPLERS["ppg"][1](trial.params)["policy_kwargs"]
    policy_kwargs = PPG.load(tmp_path / "trials" / "trial_0" / "best_model.zip").policy_kwargs
    assert policy_kwargs["ortho_init"] is False
    assert (policy_kwargs["net_arch"], policy_kwargs["activation_fn"]) == (expected["net_arch"], expected["activation_fn"])

    saved = retrain(url, 0, tmp_path, "--conf-file", str(conf))
    assert saved["policy_kwargs"]["ortho_init"] is False
    assert saved["policy_kwargs"]["net_arch"] == expected["net_arch"]
    # the same with the entry's policy_kwargs given on the command line (-params) instead of in the file
    (tmp_path / "params").mkdir()
    saved = retrain(url, 0, tmp_path / "params", "-params", "n_envs:1", "policy_kwargs:dict(ortho_init=False)")
    assert saved["policy_kwargs"]["ortho_init"] is False
    assert saved["policy_kwargs"]["net_arch"] == expected["net_arch"]
