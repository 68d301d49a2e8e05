"""``python -m sb3_pgx evaluate``: class detection, agreement with evaluate_policy, clear errors."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import pytest
from gymnasium.envs.classic_control import CartPoleEnv
from sb3_contrib import QRDQN, TRPO, RecurrentPPO
from stable_baselines3 import A2C, DDPG, DQN, PPO, SAC, TD3
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from sb3_pgx.evaluate import detect_algorithm, evaluate, known_algorithms, saved_attributes
from sb3_pgx.evaluate import main as evaluate_main
from tests.algos import ALGO_CASES

OURS = {"ppg", "npg", "vpg", "ppo_kl", "ppo_kfold", "trpo_kfold", "npg_kfold", "acktr"}


@pytest.mark.parametrize("name", sorted(OURS))
def test_evaluate_matches_evaluate_policy(name, tmp_path):
    algo_class, kwargs = ALGO_CASES[name]
    model = algo_class("MlpPolicy", "CartPole-v1", seed=0, **kwargs)
    model.learn(256)
    model.save(tmp_path / "model.zip")

    mean, _, length, _, detected = evaluate(tmp_path / "model.zip", "CartPole-v1", n_episodes=3, seed=5)
    assert detected == name

    env = gym.make("CartPole-v1")
    env.reset(seed=5)
    expected, _ = evaluate_policy(
        type(model).load(tmp_path / "model.zip"), DummyVecEnv([lambda: Monitor(env)]), n_eval_episodes=3
    )
    assert mean == pytest.approx(expected)
    assert length > 0


@pytest.mark.parametrize(
    ("key", "cls", "env_id"),
    [
        ("ppo", PPO, "CartPole-v1"),
        ("a2c", A2C, "CartPole-v1"),
        ("trpo", TRPO, "CartPole-v1"),
        ("dqn", DQN, "CartPole-v1"),
        ("qrdqn", QRDQN, "CartPole-v1"),
        ("sac", SAC, "Pendulum-v1"),
        ("td3", TD3, "Pendulum-v1"),
        # DDPG is a TD3 with fixed arguments; SB3 does not store the class: told apart by the values saved for them
        ("ddpg", DDPG, "Pendulum-v1"),
        # RecurrentPPO takes PPO's arguments: told apart by its policy class, which PPO cannot load
        ("ppo_lstm", RecurrentPPO, "CartPole-v1"),
    ],
)
def test_detects_sb3_and_contrib_classes(key, cls, env_id, tmp_path):
    kwargs = {"buffer_size": 1000} if key in ("dqn", "qrdqn", "sac", "td3", "ddpg") else {}
    cls("MlpLstmPolicy" if key == "ppo_lstm" else "MlpPolicy", env_id, **kwargs).save(tmp_path / "m.zip")
    assert detect_algorithm(*saved_attributes(tmp_path / "m.zip"), known_algorithms()) == key


def test_cli_labels_a_ddpg_zip_ddpg(tmp_path, capsys):
    DDPG("MlpPolicy", "Pendulum-v1", buffer_size=1000).save(tmp_path / "ddpg.zip")
    assert evaluate_main([str(tmp_path / "ddpg.zip"), "--env", "Pendulum-v1", "--n-episodes", "1"]) == 0
    assert f"{tmp_path / 'ddpg.zip'} (ddpg) on Pendulum-v1, 1 episode, deterministic=True" in capsys.readouterr().out


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sb3_pgx", "evaluate", *args], capture_output=True, text=True, timeout=300)


def test_cli_prints_mean_and_fails_clearly(tmp_path):
    algo_class, kwargs = ALGO_CASES["ppg"]
    algo_class("MlpPolicy", "CartPole-v1", seed=0, **kwargs).save(tmp_path / "ppg.zip")
    ok = run_cli(str(tmp_path / "ppg.zip"), "--env", "CartPole-v1", "--n-episodes", "2")
    assert ok.returncode == 0, ok.stderr[-2000:]
    assert "(ppg)" in ok.stdout and "mean return" in ok.stdout

    missing = run_cli(str(tmp_path / "nope.zip"), "--env", "CartPole-v1")
    assert missing.returncode == 2 and "no model file" in missing.stderr

    (tmp_path / "corrupt.zip").write_bytes(b"not a zip at all")
    corrupt = run_cli(str(tmp_path / "corrupt.zip"), "--env", "CartPole-v1")
    assert corrupt.returncode == 2 and "not a Stable-Baselines3 model zip" in corrupt.stderr

    mismatch = run_cli(str(tmp_path / "ppg.zip"), "--env", "Pendulum-v1")
    assert mismatch.returncode == 2 and "cannot use" in mismatch.stderr
    assert "Traceback" not in missing.stderr + corrupt.stderr + mismatch.stderr


def test_render_shows_episodes_and_refuses_envs_that_cannot(tmp_path, monkeypatch):
    """--render runs the episodes in render_mode='human' (pygame's dummy video driver here)."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    algo_class, kwargs = ALGO_CASES["ppg"]
    algo_class("MlpPolicy", "CartPole-v1", seed=0, **kwargs).save(tmp_path / "ppg.zip")
    mean, _, length, _, _ = evaluate(tmp_path / "ppg.zip", "CartPole-v1", n_episodes=1, render=True)
    assert length >= 1 and mean == length  # CartPole pays 1 per step

    from sb3_pgx.evaluate import EvaluationError

    with pytest.raises(EvaluationError, match="choose one of --render"):
        evaluate(tmp_path / "ppg.zip", "CartPole-v1", render=True, video_folder=str(tmp_path))
    ok = run_cli(str(tmp_path / "ppg.zip"), "--env", "CartPole-v1", "--n-episodes", "1", "--render")
    assert ok.returncode == 0, ok.stderr[-2000:]

    class NoRenderCartPole(CartPoleEnv):
        metadata = {**CartPoleEnv.metadata, "render_modes": []}

    gym.register("NoRenderCartPole-v0", entry_point=NoRenderCartPole)
    try:
        with pytest.raises(EvaluationError, match="cannot render in mode 'human'"):
            evaluate(tmp_path / "ppg.zip", "NoRenderCartPole-v0", n_episodes=1, render=True)
    finally:
        del gym.envs.registry["NoRenderCartPole-v0"]


@pytest.fixture
def ppo_zip(tmp_path):
    PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32, seed=0).save(tmp_path / "ppo.zip")
    return tmp_path / "ppo.zip"


def save_statistics(path, env_id: str = "CartPole-v1") -> None:
    env = VecNormalize(make_vec_env(env_id, n_envs=1, seed=0))
    env.reset()
    for _ in range(20):
        env.step([env.action_space.sample()])
    env.save(str(path))
    env.close()


def vecnormalize_notice(err: str) -> str:
    lines = [line for line in err.splitlines() if "VecNormalize statistics" in line]
    assert len(lines) == 1, err
    return lines[0]


def test_cli_says_which_vecnormalize_statistics_it_applies(ppo_zip, capsys):
    folder = ppo_zip.parent
    args = [str(ppo_zip), "--env", "CartPole-v1", "--n-episodes", "1"]
    assert evaluate_main(args) == 0
    assert vecnormalize_notice(capsys.readouterr().err).endswith(
        "VecNormalize statistics: none found beside the model (give --vecnormalize FILE if it was trained with them)"
    )

    # one file named like VecNormalize statistics beside the model: SB3's documentation calls it vec_normalize.pkl
    save_statistics(folder / "vec_normalize.pkl")
    assert evaluate_main(args) == 0
    assert vecnormalize_notice(capsys.readouterr().err) == (
        f"python -m sb3_pgx evaluate: VecNormalize statistics: {folder / 'vec_normalize.pkl'}"
    )
    # more specific names win over it: vecnormalize.pkl, then <model stem>_vecnormalize.pkl
    for name in ("vecnormalize.pkl", "ppo_vecnormalize.pkl"):
        save_statistics(folder / name)
        assert evaluate_main(args) == 0
        assert vecnormalize_notice(capsys.readouterr().err).endswith(f"VecNormalize statistics: {folder / name}")

    # an explicit choice, or none
    assert evaluate_main([*args, "--vecnormalize", str(folder / "vec_normalize.pkl")]) == 0
    assert vecnormalize_notice(capsys.readouterr().err).endswith(f"statistics: {folder / 'vec_normalize.pkl'}")
    assert evaluate_main([*args, "--no-vecnormalize"]) == 0
    assert vecnormalize_notice(capsys.readouterr().err).endswith("VecNormalize statistics: none (--no-vecnormalize)")


def test_checkpoint_statistics_go_with_their_checkpoint(tmp_path, capsys):
    """SB3's CheckpointCallback(save_vecnormalize=True) writes rl_model_vecnormalize_<N>_steps.pkl."""
    for steps in (100, 200):
        PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32).save(tmp_path / f"rl_model_{steps}_steps.zip")
        save_statistics(tmp_path / f"rl_model_vecnormalize_{steps}_steps.pkl")
    assert evaluate_main([str(tmp_path / "rl_model_100_steps.zip"), "--env", "CartPole-v1", "--n-episodes", "1"]) == 0
    assert vecnormalize_notice(capsys.readouterr().err).endswith(f"{tmp_path / 'rl_model_vecnormalize_100_steps.pkl'}")


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("python -m sb3_pgx evaluate: error: "), err
    return lines[0]


def test_cli_vecnormalize_errors_are_one_line(ppo_zip, capsys):
    folder = ppo_zip.parent
    args = [str(ppo_zip), "--env", "CartPole-v1", "--n-episodes", "1"]
    assert evaluate_main([*args, "--vecnormalize", str(folder / "missing.pkl")]) == 2
    assert "no VecNormalize statistics file at" in one_error_line(capsys.readouterr().err)

    save_statistics(folder / "pendulum_vecnormalize.pkl", "Pendulum-v1")  # observations of shape (3,), not (4,)
    assert evaluate_main([*args, "--vecnormalize", str(folder / "pendulum_vecnormalize.pkl")]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert f"VecNormalize statistics {folder / 'pendulum_vecnormalize.pkl'} do not fit CartPole-v1" in line

    (folder / "notes.pkl").write_bytes(b"not a pickle")
    assert evaluate_main([*args, "--vecnormalize", str(folder / "notes.pkl")]) == 2
    assert "is not a VecNormalize statistics file" in one_error_line(capsys.readouterr().err)

    save_statistics(folder / "other_vec_normalize.pkl")  # two candidates beside the model: which one is meant?
    assert evaluate_main(args) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "several VecNormalize statistics beside ppo.zip (other_vec_normalize.pkl, pendulum_vecnormalize.pkl)" in line


def test_cli_rejects_zero_episodes_in_one_line(ppo_zip, capsys):
    with pytest.raises(SystemExit) as stopped:
        evaluate_main([str(ppo_zip), "--env", "CartPole-v1", "--n-episodes", "0"])
    assert stopped.value.code == 2
    assert "argument --n-episodes: must be at least 1, not 0" in one_error_line(capsys.readouterr().err)
    from sb3_pgx.evaluate import EvaluationError

    with pytest.raises(EvaluationError, match="at least 1"):
        evaluate(ppo_zip, "CartPole-v1", n_episodes=0)


def test_cli_accepts_a_model_path_without_zip_as_sb3_load_does(ppo_zip, capsys):
    assert evaluate_main([str(ppo_zip.with_suffix("")), "--env", "CartPole-v1", "--n-episodes", "2"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{ppo_zip} (ppo) on CartPole-v1, 2 episodes,"), out
    assert evaluate_main([str(ppo_zip.with_name("nope")), "--env", "CartPole-v1"]) == 2
    assert "no model file at" in one_error_line(capsys.readouterr().err)


def test_statistics_named_after_another_model_are_not_picked_up(tmp_path):
    from sb3_pgx.evaluate import find_vecnormalize

    for name in ("hopper_npg.zip", "hopper_npg_vecnormalize.pkl", "cartpole_ppg.zip"):
        (tmp_path / name).write_bytes(b"")
    assert find_vecnormalize(tmp_path / "cartpole_ppg.zip", "CartPole-v1") is None
    assert find_vecnormalize(tmp_path / "hopper_npg.zip", "Hopper-v5") == tmp_path / "hopper_npg_vecnormalize.pkl"
    (tmp_path / "stats_vecnormalize.pkl").write_bytes(b"")  # no stats.zip: a lone file is still found
    assert find_vecnormalize(tmp_path / "cartpole_ppg.zip", "CartPole-v1") == tmp_path / "stats_vecnormalize.pkl"


def test_cli_uses_one_torch_thread_unless_told(ppo_zip, monkeypatch):
    import torch

    for variable in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        monkeypatch.delenv(variable, raising=False)
    calls: list[int] = []
    monkeypatch.setattr(torch, "set_num_threads", calls.append)
    args = [str(ppo_zip), "--env", "CartPole-v1", "--n-episodes", "1"]
    assert evaluate_main(args) == 0
    assert evaluate_main([*args, "--num-threads", "-1"]) == 0  # torch's own choice
    assert evaluate_main([*args, "--num-threads", "2"]) == 0
    monkeypatch.setenv("OMP_NUM_THREADS", "2")  # the user's thread setting is kept
    assert evaluate_main(args) == 0
    assert calls == [1, 2]


def pickled_call(command: str) -> bytes:
    """A pickle that runs ``os.system(command)`` when it is loaded (how a hostile file would look)."""
    return b"cos\nsystem\n(" + f"V{command}\n".encode() + b"tR."


def with_saved_attribute(zip_path, key: str, pickled: bytes) -> None:
    """Replace one pickled attribute in a model zip's ``data``."""
    import base64
    import json
    import zipfile

    with zipfile.ZipFile(zip_path) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(entries["data"])
    data[key] = {":type:": "<class 'type'>", ":serialized:": base64.b64encode(pickled).decode()}
    entries["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(zip_path, "w") as archive:
        for name, content in entries.items():
            archive.writestr(name, content)


def test_a_zip_whose_pickles_would_run_code_is_refused_unless_trusted(ppo_zip, capsys):
    """SB3 unpickles a zip's attributes: evaluate loads only known classes, so a hostile pickle never runs."""
    marker = ppo_zip.parent / "ran"
    with_saved_attribute(ppo_zip, "policy_class", pickled_call(f"touch {marker}"))
    args = [str(ppo_zip), "--env", "CartPole-v1", "--n-episodes", "1"]
    assert evaluate_main(args) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "its saved 'policy_class' names os.system, which is not a known class" in line and "--trust" in line
    assert not marker.exists()
    assert evaluate_main([*args, "--trust"]) == 2  # SB3's own load runs the pickle, then fails on what it returned
    assert marker.exists()


def test_a_vecnormalize_file_whose_pickle_would_run_code_is_refused(ppo_zip, capsys):
    marker = ppo_zip.parent / "ran"
    (ppo_zip.parent / "hostile.pkl").write_bytes(pickled_call(f"touch {marker}"))
    args = [str(ppo_zip), "--env", "CartPole-v1", "--n-episodes", "1", "--vecnormalize", str(ppo_zip.parent / "hostile.pkl")]
    assert evaluate_main(args) == 2
    assert "names os.system, which is not a known class" in one_error_line(capsys.readouterr().err)
    assert not marker.exists()


def test_a_zip_with_a_lambda_schedule_loads_without_trust(tmp_path):
    """A schedule that is a function only matters for training: it is replaced by a constant, not unpickled."""
    model = PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32, learning_rate=lambda progress: 3e-4 * progress)
    model.save(tmp_path / "lambda.zip")
    mean, *_ = evaluate(tmp_path / "lambda.zip", "CartPole-v1", n_episodes=1)
    assert mean > 0
    import base64
    import json
    import zipfile

    from sb3_pgx.common.safe_load import refused_global

    data = json.loads(zipfile.ZipFile(tmp_path / "lambda.zip").read("data"))
    assert refused_global(base64.b64decode(data["learning_rate"][":serialized:"])) is not None  # it was a function


def rewritten(source, target, data_change=None, info_change=None):
    """A copy of the model zip ``source`` with its ``data`` JSON and ``system_info.txt`` changed."""
    import json
    import zipfile

    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for item in old.infolist():
            content = old.read(item.filename)
            if item.filename == "data" and data_change:
                data = json.loads(content)
                data_change(data)
                content = json.dumps(data).encode()
            if item.filename == "system_info.txt" and info_change:
                content = info_change(content.decode()).encode()
            new.writestr(item, content)
    return target


def pickled_global(module: str, name: str) -> str:
    """A pickle that names ``module.name`` (which need not exist), base64-encoded as SB3 stores it."""
    import base64

    return base64.b64encode(f"c{module}\n{name}\n.".encode()).decode()


def test_zips_of_unknown_classes_other_sb3_versions_or_another_algorithm_fail_in_one_line(ppo_zip, capsys):
    import re

    import stable_baselines3

    def policy_elsewhere(data):
        data["policy_class"][":serialized:"] = pickled_global("mypackage.policies", "MyPolicy")

    def gym_space(data):  # as Stable-Baselines3 1.x saved it: a space of the gym package
        data["observation_space"][":serialized:"] = pickled_global("gym.spaces.box", "Box")

    def old_sb3(info):
        return re.sub(r"Stable-Baselines3: \S+", "Stable-Baselines3: 1.8.0", info)

    unknown = rewritten(ppo_zip, ppo_zip.with_name("unknown.zip"), policy_elsewhere)
    old = rewritten(ppo_zip, ppo_zip.with_name("old.zip"), gym_space, old_sb3)
    version = f"(saved with Stable-Baselines3 1.8.0; this is {stable_baselines3.__version__})"
    cases = [
        ([str(unknown)], "its saved 'policy_class' names mypackage.policies.MyPolicy, which is not a known class; loading"),
        ([str(unknown), "--trust"], "cannot load " + str(unknown) + ": it needs the module 'mypackage', not installed"),
        ([str(old)], f"its saved 'observation_space' names gym.spaces.box.Box, which is not a known class {version}"),
        ([str(old), "--trust"], f"cannot load {old}: it needs the module 'gym', not installed {version}"),
        ([str(ppo_zip), "--algo", "ppg"], "; it looks like a ppo model (leave out --algo to detect it)"),
    ]
    for args, message in cases:
        assert evaluate_main([*args, "--env", "CartPole-v1", "--n-episodes", "1"], "evaluate") == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("evaluate: error: ") and message in lines[0], (args, lines)
