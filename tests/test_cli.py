"""The rl-zoo3 command line: ``python -m sb3_pgx train|enjoy`` with our algorithms and bundled YAML."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sb3_pgx.cli import with_default_conf_file, with_default_num_threads
from sb3_pgx.zoo import ZOO_ALGOS, bundled_hyperparams, hyperparams_dir
from tests.zoo import zoo_model


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sb3_pgx", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_bundled_hyperparams_cover_every_registered_algorithm():
    for key in ZOO_ALGOS:
        path = bundled_hyperparams(key)
        assert path is not None, key
        entries = yaml.safe_load(path.read_text())
        assert entries and all("policy" in v for v in entries.values())
    ppg = yaml.safe_load((hyperparams_dir() / "ppg.yml").read_text())
    assert {"CartPole-v1", "LunarLander-v3", "LunarLanderContinuous-v3", "Acrobot-v1", "Pendulum-v1"} <= set(ppg)


@pytest.mark.parametrize("env_id", ["Hopper-v5", "Walker2d-v5", "HalfCheetah-v5"])
def test_ppg_mujoco_entries_see_the_data_of_the_zoos_ppo_entries(env_id):
    """PPG's MuJoCo entries take the rollouts, optimiser and network of rl-zoo3's tuned PPO entries (the benchmarks'
    PPO settings), so a comparison of the two differs in the algorithm only; PPO's joint value loss becomes PPG's
    value epochs."""
    ppo = yaml.safe_load((hyperparams_dir().parent / "benchmarks" / "conf" / "ppo.yml").read_text())[env_id]
    ppg = yaml.safe_load((hyperparams_dir() / "ppg.yml").read_text())[env_id]
    shared = set(ppo) - {"vf_coef", "policy_kwargs"}  # (PPG's separate value network has its own loss)
    assert {key: ppg[key] for key in shared} == {key: ppo[key] for key in shared}
    assert ppg["n_value_epochs"] == ppo["n_epochs"]
    assert ppg.get("policy_kwargs", "").replace(" ", "") == ppo.get("policy_kwargs", "").replace(" ", "")


def _bundled_entries() -> list[tuple[str, str, dict]]:
    return [
        (path.stem, env_id, entry)
        for path in sorted(hyperparams_dir().glob("*.yml"))
        for env_id, entry in yaml.safe_load(path.read_text()).items()
    ]


@pytest.mark.parametrize(("algo", "env_id", "entry"), _bundled_entries(), ids=lambda v: v if isinstance(v, str) else "")
def test_every_bundled_entry_builds_its_model(algo, env_id, entry, tmp_path):
    """Each entry of each bundled YAML goes through rl-zoo3's own preprocessing into a model, so a misspelt key
    (which the algorithm's constructor rejects) or a bad value is caught without training."""
    import rl_zoo3

    with zoo_model(algo, env_id, hyperparams_dir() / f"{algo}.yml", tmp_path) as model:
        assert type(model) is rl_zoo3.ALGOS[algo]
        assert model.get_env().num_envs == entry.get("n_envs", 1)


def test_default_conf_file_only_for_our_algorithms():
    args = with_default_conf_file(["--algo", "ppg", "--env", "CartPole-v1"])
    assert args[-2] == "--conf-file" and args[-1].endswith("ppg.yml")
    assert with_default_conf_file(["--algo", "ppo", "--env", "CartPole-v1"]) == ["--algo", "ppo", "--env", "CartPole-v1"]
    user = ["--algo", "ppg", "-conf", "mine.yml"]
    assert with_default_conf_file(user) == user


@pytest.fixture
def no_thread_variables(monkeypatch):
    for variable in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        monkeypatch.delenv(variable, raising=False)


def test_one_torch_thread_unless_the_user_says_otherwise(no_thread_variables, monkeypatch):
    # the default goes first, so that any --num-threads of the user's (or an abbreviation of it) comes later and wins
    assert with_default_num_threads(["--algo", "ppg"]) == ["--num-threads", "1", "--algo", "ppg"]
    monkeypatch.setenv("OMP_NUM_THREADS", "2")  # the user's own thread setting is kept: torch's choice reads it
    assert with_default_num_threads(["--algo", "ppg"]) == ["--num-threads", "-1", "--algo", "ppg"]


def test_train_and_enjoy_set_one_torch_thread_unless_told(tmp_path, monkeypatch, no_thread_variables):
    import torch

    from sb3_pgx.cli import main

    calls: list[int] = []
    monkeypatch.setattr(torch, "set_num_threads", calls.append)
    monkeypatch.chdir(tmp_path)
    common = ["--algo", "ppo", "--env", "CartPole-v1", "-f", str(tmp_path)]
    main(["train", *common, "-n", "256", "--eval-freq", "-1"])
    main(["enjoy", *common, "-n", "10", "--no-render"])
    assert calls == [1, 1]
    main(["train", *common, "-n", "256", "--eval-freq", "-1", "--num-threads", "-1"])  # -1: torch's own choice
    main(["enjoy", *common, "-n", "10", "--no-render", "--num-threads", "3"])
    main(["enjoy", *common, "-n", "10", "--no-render", "--num-t", "2"])  # argparse accepts abbreviations
    assert calls == [1, 1, 3, 2]
    monkeypatch.setenv("MKL_NUM_THREADS", "2")
    main(["enjoy", *common, "-n", "10", "--no-render"])
    assert calls == [1, 1, 3, 2]


def test_help_names_our_num_threads_default(tmp_path):
    for command in ("train", "enjoy"):
        result = run_cli(command, "--help", cwd=tmp_path)
        assert result.returncode == 0, result.stderr[-3000:]
        assert "--num-threads defaults to 1 here" in result.stdout
        ours = ("--log-formats FORMAT", "--check-finite", "--heartbeat-interval", "--bound NAME", "--resume RUN_FOLDER")
        assert [flag in result.stdout for flag in ours] == [command == "train"] * len(ours), result.stdout[-2000:]
        assert not list(tmp_path.iterdir())  # asking for help leaves no run folder


def test_log_formats_write_sb3_logger_files_into_the_run_folder(tmp_path, monkeypatch):
    from sb3_pgx.cli import main

    monkeypatch.chdir(tmp_path)
    common = ["train", "--algo", "ppo", "--env", "CartPole-v1", "-f", str(tmp_path), "-n", "512", "--eval-freq", "-1"]
    main([*common, "--log-formats", "csv", "json"])
    run_dir = tmp_path / "ppo" / "CartPole-v1_1"
    header = (run_dir / "progress.csv").read_text().splitlines()[0].split(",")
    assert "time/total_timesteps" in header and "train/approx_kl" in header
    assert (run_dir / "progress.json").read_text().strip()
    main(common)  # without the flag: SB3's default logger, no files
    assert not (tmp_path / "ppo" / "CartPole-v1_2" / "progress.csv").exists()


@pytest.mark.parametrize(
    ("formats", "message"),
    [(["--log-formats"], "--log-formats needs at least one of"), (["--log-formats", "xml"], "unknown format 'xml'")],
)
def test_bad_log_formats_are_one_line_errors(tmp_path, formats, message):
    result = run_cli("train", "--algo", "ppo", "--env", "CartPole-v1", "-f", str(tmp_path), *formats, cwd=tmp_path)
    assert result.returncode == 2 and message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert not (tmp_path / "ppo").exists()


def test_train_and_enjoy_ppg(tmp_path):
    train = run_cli(
        "train",
        "--algo",
        "ppg",
        "--env",
        "CartPole-v1",
        "-n",
        "512",
        "-f",
        str(tmp_path),
        "--seed",
        "1",
        "--eval-freq",
        "256",
        "--eval-episodes",
        "2",
        "-params",
        "n_policy_iterations:2",
        "aux_batch_size:128",
        cwd=tmp_path,
    )
    assert train.returncode == 0, train.stderr[-3000:]
    assert "hyperparams/ppg.yml" in train.stdout
    run_dir = tmp_path / "ppg" / "CartPole-v1_1"
    assert (run_dir / "CartPole-v1.zip").exists()
    assert (run_dir / "evaluations.npz").exists()
    # -params reaches the model: the zoo saves the final hyperparameters (an OrderedDict) beside the model
    saved = yaml.load((run_dir / "CartPole-v1" / "config.yml").read_text(), Loader=yaml.UnsafeLoader)
    assert saved["n_policy_iterations"] == 2 and saved["n_aux_epochs"] == 6

    enjoy = run_cli(
        "enjoy", "--algo", "ppg", "--env", "CartPole-v1", "-f", str(tmp_path), "-n", "200", "--no-render", cwd=tmp_path
    )
    assert enjoy.returncode == 0, enjoy.stderr[-3000:]
    assert "Mean reward" in enjoy.stdout or "Episodes" in enjoy.stdout


def test_zoo_ppo_still_uses_zoo_hyperparams(tmp_path):
    train = run_cli("train", "--algo", "ppo", "--env", "CartPole-v1", "-n", "256", "-f", str(tmp_path), cwd=tmp_path)
    assert train.returncode == 0, train.stderr[-3000:]
    assert "rl_zoo3/hyperparams/ppo.yml" in train.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["train", "--algo", "nope", "--env", "CartPole-v1"], "argument --algo: invalid choice: 'nope'"),
        (["train", "--algo", "ppg", "--env", "NoSuchEnv-v0"], "unknown env 'NoSuchEnv-v0'"),
        (["frobnicate"], "unknown command 'frobnicate'"),
    ],
)
def test_bad_command_lines_get_clear_errors(tmp_path, args, message):
    """One line on stderr, exit code 2, for rl-zoo3's own argparse errors as for ours."""
    result = run_cli(*args, "-f", str(tmp_path), cwd=tmp_path) if args[0] == "train" else run_cli(*args, cwd=tmp_path)
    assert result.returncode == 2
    assert len(result.stderr.splitlines()) == 1 and message in result.stderr, result.stderr


def test_shared_algo_file_only_used_for_its_own_envs(tmp_path, monkeypatch):
    """Our ppo.yml/ddpg.yml (path-following entries) must not shadow the zoo's settings for other envs."""
    import sb3_pgx.zoo

    ours = tmp_path / "ppo.yml"
    ours.write_text("PathFollowing-v0:\n  policy: 'MlpPolicy'\n  n_timesteps: !!float 1e5\n")
    monkeypatch.setattr(sb3_pgx.zoo, "bundled_hyperparams", lambda algo: ours if algo == "ppo" else None)
    assert with_default_conf_file(["--algo", "ppo", "--env", "CartPole-v1"]) == ["--algo", "ppo", "--env", "CartPole-v1"]
    assert with_default_conf_file(["--algo", "ppo", "--env", "PathFollowing-v0"])[-1] == str(ours)


@pytest.mark.parametrize("algo", sorted(ZOO_ALGOS))
def test_enjoy_loads_best_and_checkpoint_models(algo, tmp_path, capsys, monkeypatch):
    """``enjoy --load-best`` and ``--load-checkpoint`` (rl-zoo3's own loaders) work for each of our algorithms."""
    from sb3_pgx.cli import main

    monkeypatch.chdir(tmp_path)
    common = ["--algo", algo, "--env", "CartPole-v1", "-f", str(tmp_path)]
    main(["train", *common, "-n", "2048", "--seed", "0", "--eval-freq", "1024", "--eval-episodes", "2", "--save-freq", "1024"])
    run_dir = tmp_path / algo / "CartPole-v1_1"
    assert (run_dir / "best_model.zip").exists()
    checkpoints = sorted(run_dir.glob("rl_model_*_steps.zip"))
    assert checkpoints, sorted(p.name for p in run_dir.iterdir())
    steps = checkpoints[0].name.split("_")[2]
    capsys.readouterr()

    for flag in (["--load-best"], ["--load-checkpoint", steps]):
        main(["enjoy", *common, "--exp-id", "1", "-n", "1100", "--no-render", *flag])
        out = capsys.readouterr().out
        loaded = run_dir / ("best_model.zip" if flag[0] == "--load-best" else checkpoints[0].name)
        assert f"Loading {loaded}" in out, out[-2000:]
        assert "Episode Reward" in out, out[-2000:]


def test_runs_started_together_each_get_their_own_folder(tmp_path):
    """rl-zoo3 numbers a run folder when it starts and creates it later: runs started together used to share one."""
    command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", "ppo", "--env", "CartPole-v1", "-n", "128", "-f", "logs"]
    command += ["-params", "n_steps:64", "batch_size:64", "n_envs:1"]
    runs = [
        subprocess.Popen([*command, "--seed", str(seed)], cwd=tmp_path, stdout=subprocess.PIPE, text=True) for seed in range(3)
    ]
    outputs = [process.communicate(timeout=300)[0] for process in runs]
    assert [process.returncode for process in runs] == [0, 0, 0], outputs
    folders = [re.search(r"Saving to (\S+)", out).group(1) for out in outputs]
    assert sorted(folders) == [f"logs/ppo/CartPole-v1_{n}" for n in (1, 2, 3)], folders
    for folder in folders:
        assert (tmp_path / folder / "CartPole-v1.zip").is_file() and len(list((tmp_path / folder).glob("*.monitor.csv"))) == 1


def test_a_run_folder_taken_meanwhile_is_not_written_into(tmp_path):
    from sb3_pgx.cli import claim_run_folder

    taken = tmp_path / "ppo" / "CartPole-v1_1"
    taken.mkdir(parents=True)
    (taken / "CartPole-v1.zip").write_bytes(b"another run's model")
    assert claim_run_folder(str(taken), "CartPole-v1") == str(tmp_path / "ppo" / "CartPole-v1_2")
    assert (taken / "CartPole-v1.zip").read_bytes() == b"another run's model"
    assert claim_run_folder(str(tmp_path / "ppo" / "CartPole-v1_3"), "CartPole-v1").endswith("CartPole-v1_3")
