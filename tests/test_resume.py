"""Training killed with SIGKILL resumes from its last checkpoint: real ``python -m sb3_pgx train`` processes.

Each cell of the matrix (five algorithms, with and without VecNormalize) trains with frequent checkpoints, is killed
twice at a random moment after a checkpoint of the current process exists, and is resumed each time with ``--resume
RUN_FOLDER``; the last process must finish the budget. After every kill, every zip left behind must load. The
resumed run must continue the step count (checkpoint names and the final ``num_timesteps``) and the VecNormalize
statistics (their observation count keeps growing from the checkpoint's instead of starting again). Resuming twice
from one checkpoint with the same seed must give the same final weights: what a resumed run does depends only on the
checkpoint and the seed. It does not equal the run that was never killed: the environments restart their episodes,
the random streams are seeded again and the rollout in progress is collected again (see docs/reliability.md).
"""

from __future__ import annotations

import itertools
import os
import pickle
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch as th
from stable_baselines3.common.vec_env import VecNormalize

from sb3_pgx.zoo import ZOO_ALGOS

BUDGET = 4000
SAVE_FREQ = 250  # steps per env between checkpoints
#: (algo, env, hyperparameters): small rollouts, so that a few seconds hold several checkpoints
CELLS = {
    "ppg": ("CartPole-v1", ["n_steps:128", "batch_size:64", "aux_batch_size:64", "n_policy_iterations:2"]),
    "ppo_kl": ("Pendulum-v1", ["n_steps:128", "batch_size:64"]),
    "trpo_kfold": ("CartPole-v1", ["n_steps:128", "batch_size:64", "n_folds:2"]),
    "npg": ("Pendulum-v1", ["n_steps:128", "batch_size:64"]),
    "acktr": ("CartPole-v1", ["n_steps:16"]),
}
KILLS_PER_CELL = 2


def train(algo: str, tmp_path: Path, *extra: str) -> subprocess.Popen:
    env, params = CELLS[algo]
    command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", algo, "--env", env, "-n", str(BUDGET), "--seed", "3"]
    command += ["--save-freq", str(SAVE_FREQ), "-f", "logs", "-params", "n_envs:2", *params, *extra]
    log = (tmp_path / "train.out").open("a")
    return subprocess.Popen(command, cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT, text=True)


def run_folders(tmp_path: Path, algo: str) -> list[Path]:
    env = CELLS[algo][0]
    folders = (tmp_path / "logs" / algo).glob(f"{env}_*")
    return sorted(folders, key=lambda folder: int(folder.name.rsplit("_", 1)[1]))


def checkpoint_steps(folder: Path) -> list[int]:
    return sorted(int(re.search(r"_(\d+)_steps", p.name).group(1)) for p in folder.glob("rl_model_*_steps.zip"))


def kill_after_a_checkpoint(process: subprocess.Popen, tmp_path: Path, algo: str, n_folders: int) -> None:
    """SIGKILL ``process`` at a random moment once the run folder it made holds its first or second checkpoint (so
    that it has not finished the budget yet)."""
    deadline = time.monotonic() + 300
    wanted = random.choice([1, 2])
    while not (len(folders := run_folders(tmp_path, algo)) > n_folders and len(checkpoint_steps(folders[-1])) >= wanted):
        assert process.poll() is None, (tmp_path / "train.out").read_text()[-3000:]
        assert time.monotonic() < deadline, "no checkpoint"
        time.sleep(0.02)
    time.sleep(random.uniform(0.0, 0.2))
    os.kill(process.pid, signal.SIGKILL)
    process.wait(timeout=60)


def statistics(path: Path) -> VecNormalize:
    with path.open("rb") as file:
        return pickle.load(file)


def assert_every_zip_loads(folder: Path, algo: str) -> None:
    """Every model and statistics file the run left: not the temporary file of a save the kill cut short (hidden,
    never renamed into place)."""
    for path in folder.glob("[!.]*.zip"):
        ZOO_ALGOS[algo].load(path, device="cpu")
    for path in folder.rglob("[!.]*vecnormalize*.pkl"):
        assert isinstance(statistics(path), VecNormalize)


@pytest.mark.slow
@pytest.mark.parametrize("normalize", [False, True], ids=["raw", "vecnormalize"])
@pytest.mark.parametrize("algo", list(CELLS))
def test_killed_training_resumes_from_its_last_checkpoint(algo: str, normalize: bool, tmp_path: Path) -> None:
    extra = ["normalize:True"] if normalize else []
    process = train(algo, tmp_path, *extra)
    resumed_at: list[int] = []
    for kill in range(KILLS_PER_CELL):
        kill_after_a_checkpoint(process, tmp_path, algo, n_folders=kill)
        assert process.returncode == -signal.SIGKILL
        killed = run_folders(tmp_path, algo)[-1]
        assert_every_zip_loads(killed, algo)  # atomic saves: no half-written file, whenever the kill came
        resumed_at.append(checkpoint_steps(killed)[-1])
        process = train(algo, tmp_path, *extra, "--resume", str(killed.relative_to(tmp_path)))
    assert process.wait(timeout=600) == 0, (tmp_path / "train.out").read_text()[-3000:]

    output = (tmp_path / "train.out").read_text()
    assert re.findall(r"Resuming at (\d+) steps", output) == [str(steps) for steps in resumed_at]
    folders = run_folders(tmp_path, algo)
    assert len(folders) == KILLS_PER_CELL + 1
    final_folder = folders[-1]
    env = CELLS[algo][0]
    final = ZOO_ALGOS[algo].load(final_folder / f"{env}.zip", device="cpu")
    rollout = 2 * int(CELLS[algo][1][0].split(":")[1])
    assert BUDGET <= final.num_timesteps < BUDGET + rollout
    for before, after in itertools.pairwise(folders):  # each run's checkpoints continue the count before it
        if after != final_folder or checkpoint_steps(after):  # (the last run may finish before its first checkpoint)
            assert checkpoint_steps(after)[0] > checkpoint_steps(before)[-1]
    if normalize:  # the statistics went on from the checkpoint's (fresh ones would count only the steps since)
        start = resumed_at[-1]
        at_start = statistics(folders[-2] / f"rl_model_vecnormalize_{start}_steps.pkl").obs_rms.count
        at_end = statistics(final_folder / env / "vecnormalize.pkl").obs_rms.count
        assert at_end >= at_start + (final.num_timesteps - start) and at_start >= start


def test_a_resumed_run_depends_only_on_its_checkpoint_and_seed(tmp_path: Path) -> None:
    """Two runs resumed from one checkpoint with the same seed end with the same weights, bit for bit."""
    algo = "ppg"
    process = train(algo, tmp_path)
    kill_after_a_checkpoint(process, tmp_path, algo, n_folders=0)
    killed = run_folders(tmp_path, algo)[0]
    checkpoint = killed / f"rl_model_{checkpoint_steps(killed)[-1]}_steps.zip"
    finals = []
    budget = checkpoint_steps(killed)[-1] + 1000  # (a smaller budget: the last -n counts)
    for _ in range(2):
        resumed = train(algo, tmp_path, "--resume", str(checkpoint.relative_to(tmp_path)), "-n", str(budget))
        assert resumed.wait(timeout=600) == 0, (tmp_path / "train.out").read_text()[-3000:]
        finals.append(ZOO_ALGOS[algo].load(run_folders(tmp_path, algo)[-1] / "CartPole-v1.zip", device="cpu"))
    first, second = (model.policy.state_dict() for model in finals)
    assert all(th.equal(first[name], second[name]) for name in first)
    assert finals[0].num_timesteps == finals[1].num_timesteps >= budget


def test_an_off_policy_run_resumes_with_its_checkpoints_replay_buffer(tmp_path: Path) -> None:
    """With ``--save-replay-buffer`` each checkpoint of an off-policy run has its replay buffer beside it, and
    ``--resume`` loads it with the model; without one the resumed run says that its buffer starts empty."""
    from stable_baselines3.common.save_util import load_from_pkl

    def dqn(steps: int, *extra: str, logs: str = "logs", returncode: int = 0) -> str:
        command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", "dqn", "--env", "CartPole-v1", "-n", str(steps)]
        command += ["--seed", "0", "--save-freq", "200", "-f", logs, "--save-replay-buffer", "-params"]
        command += ["learning_starts:50", "train_freq:1", "gradient_steps:1", *extra]
        done = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert done.returncode == returncode, done.stderr[-3000:]
        return done.stdout + done.stderr

    dqn(400)
    first = tmp_path / "logs" / "dqn" / "CartPole-v1_1"
    buffers = sorted(p.name for p in first.glob("rl_model_replay_buffer_*"))
    assert buffers == ["rl_model_replay_buffer_200_steps.pkl", "rl_model_replay_buffer_400_steps.pkl"]
    # (SB3 calls the checkpoint callback after a step and before it stores that step's transition)
    assert load_from_pkl(first / "rl_model_replay_buffer_200_steps.pkl").size() == 199
    output = dqn(400, "--resume", str(first / "rl_model_200_steps.zip"))
    assert "Loaded the checkpoint's replay buffer: 199 transitions" in output
    # the resumed run's final buffer holds the checkpoint's transitions and its own 200
    assert load_from_pkl(tmp_path / "logs" / "dqn" / "CartPole-v1_2" / "replay_buffer.pkl").size() == 199 + 200

    # a buffer of another size, number of envs or storage than the resumed run's: one line naming each, exit code 2
    memory_saving = ("optimize_memory_usage:True", "replay_buffer_kwargs:dict(handle_timeout_termination=False)")
    for changed, named in [
        (["buffer_size:5000"], "buffer_size per env 100000 (this run: 5000)"),
        (["n_envs:2"], "n_envs 1 (this run: 2), buffer_size per env 100000 (this run: 50000)"),
        (memory_saving, "optimize_memory_usage False (this run: True), handle_timeout_termination True (this run: False)"),
    ]:
        output = dqn(400, *changed, "--resume", str(first / "rl_model_200_steps.zip"), returncode=2)
        assert f"rl_model_replay_buffer_200_steps.pkl was made with {named}: resume with" in output, output[-2000:]
        assert "Traceback" not in output

    # a memory-saving buffer resumes, and says which of its transitions the resumed run changes
    dqn(200, *memory_saving, logs="saving")
    saving = tmp_path / "saving" / "dqn" / "CartPole-v1_1"
    output = dqn(400, *memory_saving, "--resume", str(saving / "rl_model_200_steps.zip"), logs="saving")
    assert "replace the next observation of the checkpoint's last transition in 1 env(s)" in output

    # an n-step buffer keeps its own discount: resuming with another one is refused too
    dqn(200, "n_steps:3", logs="n_step")
    n_step = tmp_path / "n_step" / "dqn" / "CartPole-v1_1" / "rl_model_200_steps.zip"
    other_discount = "replay_buffer_kwargs:dict(n_steps=3, gamma=0.9)"
    output = dqn(400, "n_steps:3", other_discount, "--resume", str(n_step), logs="n_step", returncode=2)
    assert "was made with gamma 0.99 (this run: 0.9): resume with" in output, output[-2000:]

    # no buffer beside the checkpoint: an empty one, not the run's final buffer (which rl-zoo3 loads with -i)
    (first / "rl_model_replay_buffer_400_steps.pkl").unlink()
    assert load_from_pkl(first / "replay_buffer.pkl").size() == 400
    output = dqn(500, "--resume", str(first / "rl_model_400_steps.zip"))
    assert "warning: no replay buffer saved with" in output and "resumes with an empty one" in output
    assert load_from_pkl(tmp_path / "logs" / "dqn" / "CartPole-v1_3" / "replay_buffer.pkl").size() == 100


def test_a_her_run_resumes_with_its_buffer_and_refuses_another_goal_relabelling(tmp_path: Path) -> None:
    """A HER replay buffer saved beside a checkpoint resumes through ``--resume`` (its unfinished last episode ended
    where the checkpoint came), and one made with another goal relabelling than the resumed run's is refused in one
    line."""
    from stable_baselines3.common.save_util import load_from_pkl

    (tmp_path / "bit_flipping.py").write_text(
        "import gymnasium as gym\n"
        "from stable_baselines3.common.envs import BitFlippingEnv\n\n"
        "gym.register('BitFlipping-v0', entry_point=lambda: BitFlippingEnv(n_bits=4, max_steps=4))\n"
    )
    entry = {"policy": "MultiInputPolicy", "n_timesteps": 400, "buffer_size": 1000, "learning_starts": 50}
    entry |= {"replay_buffer_class": "HerReplayBuffer", "replay_buffer_kwargs": "dict(n_sampled_goal=4)"}
    (tmp_path / "her.yml").write_text(f"BitFlipping-v0: {entry}\n")

    def dqn(*extra: str, returncode: int = 0) -> str:
        command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", "dqn", "--env", "BitFlipping-v0", "--seed", "0"]
        command += ["--gym-packages", "bit_flipping", "--conf-file", "her.yml", "--save-freq", "202", "-f", "logs"]
        command += ["--save-replay-buffer", *extra]
        done = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert done.returncode == returncode, done.stderr[-3000:]
        return done.stdout + done.stderr

    dqn()
    checkpoint = tmp_path / "logs" / "dqn" / "BitFlipping-v0_1" / "rl_model_202_steps.zip"
    saved = load_from_pkl(checkpoint.with_name("rl_model_replay_buffer_202_steps.pkl"))
    assert saved.size() == 201  # (SB3 saves a checkpoint before it stores the step's transition)
    assert (saved._current_ep_start != saved.pos).any()  # the checkpoint came in the middle of an episode
    output = dqn("--resume", str(checkpoint))
    assert "Loaded the checkpoint's replay buffer: 201 transitions" in output, output[-2000:]
    assert "The last trajectory in the replay buffer will be truncated" in output  # HER ends that episode there
    output = dqn("--resume", str(checkpoint), "-params", "replay_buffer_kwargs:dict(n_sampled_goal=2)", returncode=2)
    assert "rl_model_replay_buffer_202_steps.pkl was made with n_sampled_goal 4 (this run: 2): resume with" in output
    assert "Traceback" not in output


def test_resuming_a_folder_passes_over_a_checkpoint_killed_while_saving_its_companions(tmp_path: Path) -> None:
    """A checkpoint saved without the files its run saved beside the earlier ones (a kill between the zip and them)
    is passed over for the latest complete one; a folder that never saved them resumes from its latest checkpoint."""
    from sb3_pgx.cli import checkpoint_companions, resume_point

    def resume_with(folder_or_zip: Path) -> tuple[str, str | None, str | None]:
        """The checkpoint --resume picks and the statistics and replay buffer it resumes with."""
        checkpoint = resume_point(str(folder_or_zip), [])
        companions = checkpoint_companions(Path(checkpoint))
        return checkpoint, companions["vecnormalize"], companions["replay_buffer"]

    for steps in (100, 200, 300):
        (tmp_path / f"rl_model_{steps}_steps.zip").touch()
    assert resume_with(tmp_path) == (str(tmp_path / "rl_model_300_steps.zip"), None, None)
    for steps in (100, 200):
        for kind in ("vecnormalize", "replay_buffer"):
            (tmp_path / f"rl_model_{kind}_{steps}_steps.pkl").touch()
    (tmp_path / "rl_model_vecnormalize_300_steps.pkl").touch()  # killed before the replay buffer was written
    assert resume_with(tmp_path) == (
        str(tmp_path / "rl_model_200_steps.zip"),
        str(tmp_path / "rl_model_vecnormalize_200_steps.pkl"),
        str(tmp_path / "rl_model_replay_buffer_200_steps.pkl"),
    )
    named = resume_with(tmp_path / "rl_model_300_steps.zip")  # a checkpoint named outright is taken as it is
    assert named == (str(tmp_path / "rl_model_300_steps.zip"), str(tmp_path / "rl_model_vecnormalize_300_steps.pkl"), None)
