"""Tuning survives a killed worker: real ``python -m sb3_pgx train -optimize`` processes and a real SIGKILL.

A worker is killed while its trial runs; two workers (one of them the restarted one) then share the study with
``--heartbeat-interval``. The killed trial must end FAIL (not RUNNING for ever), the study must still reach its
``--max-total-trials`` COMPLETE trials, no trial may be counted twice, and the best trial must train again through
``--trial-id``. Without heartbeats the same kill leaves the killed trial RUNNING for good and rl-zoo3 counts it: the
study ends with 2 of its 3 COMPLETE trials, on both storages (measured with the helpers below; too slow to run here
as well).
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import optuna
import pytest

from sb3_pgx.common.heartbeat import HEARTBEAT_ATTR, JournalHeartbeatStorage, heartbeat_storage, studies_with_heartbeats
from tests.test_tuning import TRIAL_ARGS, WORKER_SEEDS, assert_trial_config, cli, load_study, retrain, storage_url

MAX_TOTAL_TRIALS = 3
HEARTBEAT = "3"  # seconds; a trial silent for 6 s is stale


def worker(url: str, seed: int, tmp_path: Path, *extra: str) -> subprocess.Popen:
    args = ["-optimize", "--n-trials", "10", "--max-total-trials", str(MAX_TOTAL_TRIALS), "--n-jobs", "1"]
    args += ["--sampler", "random", "--pruner", "none", "--storage", url, "--study-name", "shared", "--no-optim-plots"]
    log = (tmp_path / f"worker{seed}.out").open("w")
    trial = [*TRIAL_ARGS, "-n", "3000"]  # a few seconds: long enough to be killed in
    command = cli(*args, "--seed", str(seed), "-f", str(tmp_path / f"worker{seed}"), *trial, *extra)
    return subprocess.Popen(command, cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT, text=True)


def running_trials(url: str) -> list[int]:
    try:
        study = load_study(url, "shared")
    except (KeyError, ValueError):  # not created yet
        return []
    return [t.number for t in study.get_trials(deepcopy=False, states=[optuna.trial.TrialState.RUNNING])]


def kill_during_a_trial(url: str, tmp_path: Path) -> int:
    """Start a worker, SIGKILL it once its first trial runs, and return that trial's number."""
    victim = worker(url, WORKER_SEEDS[0], tmp_path, "--heartbeat-interval", HEARTBEAT)
    deadline = time.monotonic() + 300
    while not (running := running_trials(url)):
        assert victim.poll() is None, (tmp_path / f"worker{WORKER_SEEDS[0]}.out").read_text()[-3000:]
        assert time.monotonic() < deadline, "no trial started"
        time.sleep(0.1)
    time.sleep(1.0)  # well inside the trial (several seconds), past its first heartbeat
    os.kill(victim.pid, signal.SIGKILL)
    victim.wait(timeout=60)
    assert victim.returncode == -signal.SIGKILL
    return running[0]


@pytest.mark.parametrize("kind", ["journal", "sqlite"])
def test_a_killed_workers_trial_fails_and_the_study_still_completes(kind: str, tmp_path: Path) -> None:
    url = storage_url(kind, tmp_path)
    killed = kill_during_a_trial(url, tmp_path)
    assert running_trials(url) == [killed]  # what the dead worker leaves behind
    # (the first: the killed worker restarted)
    workers = [worker(url, seed, tmp_path, "--heartbeat-interval", HEARTBEAT) for seed in WORKER_SEEDS]
    for seed, process in zip(WORKER_SEEDS, workers):
        assert process.wait(timeout=900) == 0, (tmp_path / f"worker{seed}.out").read_text()[-3000:]

    study = load_study(url, "shared")
    states = {t.number: t.state for t in study.trials}
    assert states[killed] == optuna.trial.TrialState.FAIL
    assert list(states.values()).count(optuna.trial.TrialState.RUNNING) == 0
    complete = [n for n, state in states.items() if state == optuna.trial.TrialState.COMPLETE]
    # (two workers finishing together may both have started one more trial: rl-zoo3 stops them at the next check)
    assert MAX_TOTAL_TRIALS <= len(complete) <= MAX_TOTAL_TRIALS + 1, states
    assert list(states.values()).count(optuna.trial.TrialState.FAIL) == 1  # the killed trial cost one trial, no more
    assert sorted(states) == list(range(len(states)))  # each trial once
    best = study.best_trial
    assert_trial_config(retrain(url, best.number, tmp_path), best)


@pytest.mark.filterwarnings("ignore:Heartbeat of storage is supposed to be used with Study.optimize")
def test_journal_heartbeats_mark_silent_trials_stale(tmp_path: Path) -> None:
    storage = heartbeat_storage(str(tmp_path / "study.log"), 1)
    assert isinstance(storage, JournalHeartbeatStorage) and storage.grace_period == 2
    study = optuna.create_study(storage=storage, study_name="s")
    beating, silent, done = study.ask(), study.ask(), study.ask()
    study.tell(done, 1.0)
    storage.record_heartbeat(done._trial_id)  # a late beat after the trial finished is ignored
    assert storage._get_stale_trial_ids(study._study_id) == []
    for trial in (beating, silent):  # beat 3 s ago
        storage.set_trial_system_attr(trial._trial_id, HEARTBEAT_ATTR, time.time() - 3)
    storage.record_heartbeat(beating._trial_id)
    assert storage._get_stale_trial_ids(study._study_id) == [silent._trial_id]
    # a second process sees the same journal
    other = JournalHeartbeatStorage(str(tmp_path / "study.log"), 1)
    assert other._get_stale_trial_ids(study._study_id) == [silent._trial_id]
    with pytest.raises(ValueError, match="heartbeat_interval must be a whole number of seconds >= 1, got 0"):
        heartbeat_storage(str(tmp_path / "study.log"), 0)


@pytest.mark.filterwarnings("ignore:Heartbeat of storage is supposed to be used with Study.optimize")
def test_opening_a_study_with_heartbeats_fails_its_stale_trials(tmp_path: Path) -> None:
    """rl-zoo3 counts RUNNING trials before it optimises: a dead worker's trial must be failed before that count."""
    url = str(tmp_path / "study.log")
    study = optuna.create_study(storage=heartbeat_storage(url, 1), study_name="s")
    study.tell(study.ask(), 1.0)
    dead = study.ask()
    study._storage.set_trial_system_attr(dead._trial_id, HEARTBEAT_ATTR, time.time() - 3)
    with studies_with_heartbeats(1):
        reopened = optuna.create_study(storage=url, study_name="s", load_if_exists=True)
    assert [t.state for t in reopened.trials] == [optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL]
    assert isinstance(reopened._storage, JournalHeartbeatStorage)
    assert "with_heartbeats" not in optuna.create_study.__name__  # put back


@pytest.mark.filterwarnings("ignore:Heartbeat of storage is supposed to be used with Study.optimize")
def test_a_worker_restarted_at_once_waits_for_the_dead_trial_to_go_stale(tmp_path: Path) -> None:
    """1 COMPLETE and a trial whose worker died a moment ago, with --max-total-trials 2: rl-zoo3 would count 2 and
    stop; opening the study waits one grace period, fails the dead trial, and the count is 1 again."""
    url = str(tmp_path / "study.log")
    study = optuna.create_study(storage=heartbeat_storage(url, 1), study_name="s")
    study.tell(study.ask(), 1.0)
    dead = study.ask()
    study._storage.record_heartbeat(dead._trial_id)  # its last beat: now
    started = time.monotonic()
    with studies_with_heartbeats(1, max_trials=2):
        reopened = optuna.create_study(storage=url, study_name="s", load_if_exists=True)
        callback = optuna.study.MaxTrialsCallback(
            2, states=(optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.RUNNING)
        )
        callback(reopened, reopened.trials[0])  # the count after a trial: settled first, so the study goes on
    assert time.monotonic() - started >= 2  # the grace period
    assert [t.state for t in reopened.trials] == [optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL]
    assert not reopened._stop_flag
    assert optuna.study.MaxTrialsCallback.__call__.__name__ == "__call__"  # put back
