"""Mistakes on the command line: one line on stderr, exit code 2, no traceback, no run folder left behind; and one
program name in every usage line."""

from __future__ import annotations

import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

import sb3_pgx
from sb3_pgx.cli import CommandLineError, check_hyperparameter_names


def run(*args: str, cwd: Path, program: tuple[str, ...] = (sys.executable, "-m", "sb3_pgx")) -> subprocess.CompletedProcess:
    return subprocess.run([*program, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def one_error_line(result: subprocess.CompletedProcess, prefix: str) -> str:
    """The single stderr line of a command line error, after checking exit code 2."""
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr[-3000:]
    assert len(lines) == 1, result.stderr[-3000:]
    assert lines[0].startswith(f"{prefix}: error: "), lines[0]
    return lines[0]


TRAIN = ("train", "--env", "CartPole-v1", "-n", "256", "--num-threads", "1")


def test_misspelt_hyperparameters_are_named_with_a_close_match_or_the_valid_ones(tmp_path):
    logs = tmp_path / "logs"
    result = run(*TRAIN, "--algo", "ppg", "-f", str(logs), "-params", "beta_clonee:2", "zzz:1", cwd=tmp_path)
    line = one_error_line(result, "python -m sb3_pgx train")
    assert "unknown hyperparameter 'beta_clonee' for ppg (in -params); did you mean 'beta_clone'?" in line
    # no close match: the keywords PPG's constructor takes
    assert "unknown hyperparameter 'zzz'" in line and "PPG takes: " in line and "n_policy_iterations" in line
    assert not logs.exists(), sorted(logs.rglob("*"))


def test_names_are_checked_along_the_mro_of_mixins_taking_kwargs():
    """KFoldPPO(KFoldMixin, PPO): the mixin's ``__init__(*args, **kwargs)`` forwards to PPO, so both sets count."""
    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    check_hyperparameter_names("ppo_kfold", {"policy": "MlpPolicy", "n_folds": 2, "clip_range": 0.1}, None, "f.yml")
    with pytest.raises(CommandLineError, match=r"'n_fold' for ppo_kfold \(in f.yml\); did you mean 'n_folds'\?"):
        check_hyperparameter_names("ppo_kfold", {"n_fold": 2}, None, "f.yml")
    with pytest.raises(CommandLineError, match=r"'seed' \(in -params\) is set from the command line: use --seed"):
        check_hyperparameter_names("ppo", {"seed": 2}, {"seed": 2}, "f.yml")


def test_unknown_env_is_one_line_with_a_close_match_and_leaves_no_folder(tmp_path):
    logs = tmp_path / "logs"
    result = run(*TRAIN, "--env", "LunarLander-v2", "-f", str(logs), cwd=tmp_path)  # the last --env counts, as in argparse
    line = one_error_line(result, "python -m sb3_pgx train")
    assert line.endswith("unknown env 'LunarLander-v2' (not in gymnasium's registry); did you mean 'LunarLander-v3'?")
    assert not logs.exists()


@pytest.mark.parametrize(
    ("params", "message"),
    [
        # rejected by PPO's constructor after rl-zoo3 has created the run folder and its envs
        (["batch_size:0"], "cannot set up ppo on CartPole-v1: `batch_size` must be greater than 1"),
        # rl-zoo3 eval()s the value
        (["learning_rate:abc"], "argument -params: cannot read 'learning_rate:abc' as NAME:VALUE"),
    ],
    ids=["bad-value", "unreadable-value"],
)
def test_bad_hyperparameter_values_are_one_line_and_leave_no_folder(params, message, tmp_path):
    logs = tmp_path / "logs"
    result = run(*TRAIN, "--algo", "ppo", "-f", str(logs), "-params", *params, cwd=tmp_path)
    assert message in one_error_line(result, "python -m sb3_pgx train")
    assert not logs.exists(), sorted(logs.rglob("*"))


def test_a_bad_value_spares_the_runs_already_there(tmp_path):
    """Only the folder of the run that failed to start is removed: earlier runs and the algo folder stay."""
    earlier = tmp_path / "logs" / "ppo" / "CartPole-v1_1"
    earlier.mkdir(parents=True)
    (earlier / "CartPole-v1.zip").write_bytes(b"a model")
    result = run(*TRAIN, "--algo", "ppo", "-f", str(tmp_path / "logs"), "-params", "batch_size:0", cwd=tmp_path)
    one_error_line(result, "python -m sb3_pgx train")
    assert sorted(path.name for path in (tmp_path / "logs" / "ppo").iterdir()) == ["CartPole-v1_1"]
    assert (earlier / "CartPole-v1.zip").read_bytes() == b"a model"


def test_version():
    result = run("--version", cwd=Path.cwd())
    assert result.returncode == 0 and result.stdout == f"sb3-pgx {sb3_pgx.__version__}\n", result


def test_top_level_help_is_aligned_and_names_the_program_once(tmp_path):
    result = run("--help", cwd=tmp_path)
    assert result.returncode == 0
    lines = result.stdout.splitlines()
    assert lines[0] == "usage: python -m sb3_pgx <command> [options]"
    commands = [line for line in lines if re.match(r"  (train|enjoy|evaluate|plot) ", line)]
    assert len(commands) == 4
    assert len({re.match(r"  \S+ +", line).end() for line in commands}) == 1, commands  # descriptions in one column
    bare = run(cwd=tmp_path)
    assert bare.returncode == 2 and bare.stderr == result.stdout


@pytest.mark.parametrize("command", ["train", "enjoy", "evaluate", "plot"])
def test_usage_lines_use_python_m_sb3_pgx(command, tmp_path):
    result = run(command, "--help", cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith(f"usage: python -m sb3_pgx {command} ["), result.stdout[:200]
    assert "sb3-pgx " + command not in result.stdout and f"usage: sb3_pgx {command}" not in result.stdout


def test_console_script_names_itself_sb3_pgx_everywhere(tmp_path):
    declared = [entry for entry in importlib.metadata.entry_points(group="console_scripts") if entry.name == "sb3-pgx"]
    assert [entry.value for entry in declared] == ["sb3_pgx.cli:main"]  # the installed package declares the script
    # where pip puts scripts: the environment's folder, or the user's (pip install --user)
    folders = [sysconfig.get_path("scripts"), sysconfig.get_path("scripts", f"{os.name}_user")]
    found = [shutil.which("sb3-pgx", path=folder) for folder in folders]
    assert any(found), f"the sb3-pgx console script is not installed in {' or '.join(folders)}"
    script = next(path for path in found if path)
    outputs = []
    for args in (["--help"], ["train", "--help"], ["evaluate", "--help"]):
        result = run(*args, cwd=tmp_path, program=(str(script),))
        assert result.returncode == 0, result.stderr[-2000:]
        assert result.stdout.startswith(f"usage: sb3-pgx {args[0] if len(args) > 1 else '<command>'}"), result.stdout[:200]
        outputs.append(result.stdout)
    error = run("evaluate", cwd=tmp_path, program=(str(script),))
    assert "the following arguments are required" in one_error_line(error, "sb3-pgx evaluate")
    unknown = run("frobnicate", cwd=tmp_path, program=(str(script),))
    assert "unknown command 'frobnicate'" in one_error_line(unknown, "sb3-pgx")
    assert not any("python -m sb3_pgx" in text or "sb3_pgx train" in text for text in outputs)


def test_a_type_error_of_the_class_is_one_line_too(tmp_path):
    logs = tmp_path / "logs"
    result = run(*TRAIN, "--algo", "ppg", "-f", str(logs), "-params", "n_aux_epochs:2.5", cwd=tmp_path)
    line = one_error_line(result, "python -m sb3_pgx train")  # the constructor's type hint, checked before it runs
    assert "hyperparameter 'n_aux_epochs' (in -params) must be int, got 2.5" in line
    assert not logs.exists()


def test_keys_the_zoo_takes_out_later_are_not_reported():
    """rl-zoo3 turns DDPG/TD3's noise_type and noise_std into action_noise after the hyperparameters are read."""
    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    check_hyperparameter_names("ddpg", {"noise_type": "ornstein-uhlenbeck", "noise_std": 0.2, "gamma": 0.98}, None, "x.yml")
    with pytest.raises(CommandLineError, match="noise_typo"):
        check_hyperparameter_names("ddpg", {"noise_typo": "normal"}, None, "x.yml")


def test_path_following_trains_in_subprocess_envs(tmp_path):
    """SubprocVecEnv's workers see the path-following environments (registered by the command line's module)."""
    logs = tmp_path / "logs"
    result = run(
        "train", "--algo", "ppo", "--env", "PathFollowing-v0", "--vec-env", "subproc", "-n", "64", "--num-threads", "1",
        "-f", str(logs), "--eval-freq", "-1", "-params", "n_envs:2", "n_steps:32", "batch_size:32", "n_epochs:1",
        cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    assert (logs / "ppo" / "PathFollowing-v0_1" / "PathFollowing-v0.zip").is_file()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--heartbeat-interval", "0"], "--heartbeat-interval: must be at least 1, not 0"),
        (["--heartbeat-interval"], "--heartbeat-interval needs a value"),
        (["--heartbeat-interval=5"], "--heartbeat-interval is for tuning: it needs -optimize and --storage"),
    ],
    ids=["zero", "missing", "not-tuning"],
)
def test_heartbeat_interval_is_checked(extra, message, tmp_path):
    result = run(*TRAIN, "--algo", "ppo", "-f", str(tmp_path / "logs"), *extra, cwd=tmp_path)
    assert message in one_error_line(result, "python -m sb3_pgx train")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--bound", "batch_size_pow=5:10"], "--bound is for tuning: it needs -optimize"),
        # known only once the sampler has drawn: a misspelt name would otherwise tune the whole space
        (["-optimize", "--bound", "batch_sizepow=5:10"], "--bound batch_sizepow: the sampler draws no such parameter"),
        (["-optimize", "--bound", "batch_size_pow=11:12"], "--bound batch_size_pow=11:12 leaves nothing of the sampler's"),
    ],
    ids=["not-tuning", "unknown-name", "empty"],
)
def test_bounds_are_checked(extra, message, tmp_path):
    result = run(*TRAIN, "--algo", "ppo", "-f", str(tmp_path / "logs"), "-n", "64", "--n-trials", "1", *extra, cwd=tmp_path)
    assert message in one_error_line(result, "python -m sb3_pgx train")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--bound", "batch_size_pow"], "--bound needs NAME=LOW:HIGH or NAME=A,B,..."),
        (["--bound"], "--bound needs NAME=LOW:HIGH or NAME=A,B,..."),
        (["--bound=batch_size_pow=a:b"], "--bound batch_size_pow: 'a:b' is not LOW:HIGH with two numbers"),
        (["--bound=n_epochs=1,5", "--bound=n_epochs=5"], "--bound n_epochs is given twice"),
    ],
    ids=["no-range", "no-value", "not-numbers", "twice"],
)
def test_bound_arguments_are_checked_before_the_zoo_starts(extra, message):
    from sb3_pgx.cli import CommandLineError, split_bounds

    with pytest.raises(CommandLineError) as error:
        split_bounds(["--algo", "ppo", "-optimize", *extra])
    assert message in str(error.value)


def test_bound_arguments_leave_the_rest_for_the_zoo():
    from sb3_pgx.cli import split_bounds

    rest, bounds = split_bounds(["-optimize", "--bound", "n_epochs=1,5", "-n", "64", "--bound=batch_size_pow=5:10"])
    assert rest == ["-optimize", "-n", "64"]
    assert {name: str(bound) for name, bound in bounds.items()} == {"n_epochs": "1,5", "batch_size_pow": "5:10"}


@pytest.mark.parametrize(
    ("entry", "extra", "message"),
    [
        ({"n_step": 64}, [], "unknown hyperparameter 'n_step' for ppo (in bad.yml); did you mean 'n_steps'?"),
        # SB3's PPO would fail later with "'>' not supported between instances of 'str' and 'int'"
        ({"n_steps": "64"}, [], "hyperparameter 'n_steps' (in bad.yml) must be int, got '64'"),
        ({"n_timesteps": "abc"}, [], "'n_timesteps' (in bad.yml) must be a whole number >= 0, got 'abc'"),
        ({}, ["--env", "PathFollowing-v0", "--env-kwargs", "max_speed:-1"], "max_speed must be > 0, got -1"),
    ],
    ids=["unknown-key", "wrong-type", "zoo-key", "env-keyword"],
)
def test_bad_yaml_entries_and_env_keywords_are_one_line_naming_the_key(entry, extra, message, tmp_path):
    import yaml

    config = {env: {"policy": "MlpPolicy", "n_timesteps": 256, **entry} for env in ("CartPole-v1", "PathFollowing-v0")}
    (tmp_path / "bad.yml").write_text(yaml.safe_dump(config))
    logs = tmp_path / "logs"
    result = run(*TRAIN, "--algo", "ppo", "--conf-file", "bad.yml", "-f", str(logs), *extra, cwd=tmp_path)
    assert message in one_error_line(result, "python -m sb3_pgx train")
    assert not any(path.is_file() for path in logs.rglob("*")), sorted(logs.rglob("*"))


def test_hyperparameter_types_come_from_the_constructors_hints():
    from stable_baselines3.common.noise import NormalActionNoise

    from sb3_pgx.common.typecheck import matches
    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    good = {"n_steps": 64, "gamma": 1, "learning_rate": lambda progress: 1e-3, "clip_range_vf": None, "batch_size": 64.0}
    check_hyperparameter_names("ppo", good, None, "f.yml")
    check_hyperparameter_names("ddpg", {"train_freq": (1, "episode"), "action_noise": NormalActionNoise(0, 1)}, None, "f")
    check_hyperparameter_names("ppg", {"arch": "shared", "policy_kwargs": {"net_arch": [8]}}, None, "f.yml")
    for algo, key, value, allowed in [
        ("ppo", "gamma", "0.99", "float"),
        ("ppo", "n_epochs", 2.5, "int"),
        ("ppo", "normalize_advantage", 1, "bool"),
        ("ppo", "learning_rate", [1e-3], "float or callable"),
        ("ppo", "policy_kwargs", "dict(net_arch=[8])", "dict or None"),
        ("ddpg", "action_noise", 0.1, "ActionNoise or None"),
        ("acktr", "n_steps", None, "int"),
    ]:
        with pytest.raises(CommandLineError, match=re.escape(f"hyperparameter {key!r} (in f.yml) must be {allowed}, got")):
            check_hyperparameter_names(algo, {key: value}, None, "f.yml")
    assert matches(3, int) and not matches(True, int) and matches(1e6, int) and not matches(1.5, int)
    floats = {"n_steps": 64.0, "gamma": 1.0, "batch_size": 32.0}  # YAML's 1e6 needs !!float, and gives a float
    check_hyperparameter_names("ppo", floats, None, "f.yml")
    assert floats == {"n_steps": 64, "gamma": 1.0, "batch_size": 32}
    assert [type(value) for value in floats.values()] == [int, float, int]
