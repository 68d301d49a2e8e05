"""Heartbeats for Optuna studies shared by several tuning workers, so that a killed worker's trial does not stay
RUNNING forever.

Optuna's relational storage records a heartbeat per running trial when it is built with ``heartbeat_interval``; a
worker that starts a trial first fails the trials whose heartbeat is older than the grace period
(``optuna.storages.fail_stale_trials``). Optuna's journal file storage has no heartbeat; :class:`JournalHeartbeatStorage`
adds one, kept in each trial's system attributes, so the same rule holds for journal files. rl-zoo3 counts RUNNING
trials towards ``--max-total-trials``: failing the stale ones is what lets a study still reach its count.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from typing import Any

import optuna
from optuna.storages import BaseStorage, JournalStorage, RDBStorage
from optuna.storages._heartbeat import BaseHeartbeat
from optuna.storages.journal import JournalFileBackend
from optuna.trial import FrozenTrial, TrialState

HEARTBEAT_ATTR = "sb3_pgx:heartbeat"  # seconds since the epoch at the trial's last heartbeat


class JournalHeartbeatStorage(JournalStorage, BaseHeartbeat):
    """Optuna's journal file storage with trial heartbeats.

    :param path: the journal file
    :param heartbeat_interval: seconds between two heartbeats of a running trial
    :param grace_period: seconds without a heartbeat after which a RUNNING trial counts as stale
        (default: twice ``heartbeat_interval``, as for Optuna's RDBStorage)

    Heartbeats compare wall-clock times of different workers, so workers on several machines need synchronised
    clocks (within a fraction of the grace period).
    """

    def __init__(self, path: str, heartbeat_interval: int, grace_period: int | None = None) -> None:
        super().__init__(JournalFileBackend(path))
        self.heartbeat_interval = heartbeat_interval
        self.grace_period = 2 * heartbeat_interval if grace_period is None else grace_period

    def record_heartbeat(self, trial_id: int) -> None:
        with suppress(optuna.exceptions.UpdateFinishedTrialError):  # the trial finished between two beats
            self.set_trial_system_attr(trial_id, HEARTBEAT_ATTR, time.time())

    def _get_stale_trial_ids(self, study_id: int) -> list[int]:
        now = time.time()
        stale = []
        for trial in self.get_all_trials(study_id, deepcopy=False, states=(TrialState.RUNNING,)):
            start = trial.datetime_start.timestamp() if trial.datetime_start else now
            if now - trial.system_attrs.get(HEARTBEAT_ATTR, start) > self.grace_period:
                stale.append(trial._trial_id)
        return stale

    def get_heartbeat_interval(self) -> int | None:
        return self.heartbeat_interval

    def get_heartbeat_stale_trial_callback(self) -> Callable[[optuna.Study, FrozenTrial], None] | None:
        return None


def heartbeat_storage(storage: str, heartbeat_interval: int) -> BaseStorage:
    """The storage rl-zoo3 would open for ``--storage storage`` (a journal file if it ends in ``.log``, else a
    database URL), with trial heartbeats every ``heartbeat_interval`` seconds."""
    if not isinstance(heartbeat_interval, int) or isinstance(heartbeat_interval, bool) or heartbeat_interval < 1:
        raise ValueError(f"heartbeat_interval must be a whole number of seconds >= 1, got {heartbeat_interval!r}")
    if storage.endswith(".log"):
        return JournalHeartbeatStorage(storage, heartbeat_interval)
    return RDBStorage(storage, heartbeat_interval=heartbeat_interval)


@contextmanager
def studies_with_heartbeats(heartbeat_interval: int) -> Iterator[None]:
    """While in the block, ``optuna.create_study`` (which rl-zoo3's tuning calls with the ``--storage`` text) opens
    the storage with heartbeats and fails the study's stale trials before returning it, so that a restarted worker
    does not count a dead worker's trial as running."""
    create_study = optuna.create_study

    def create_with_heartbeats(*args: Any, storage: Any = None, **kwargs: Any) -> optuna.Study:
        if isinstance(storage, JournalStorage) and not isinstance(storage, BaseHeartbeat):
            storage = heartbeat_storage(storage._backend._file_path, heartbeat_interval)  # type: ignore[attr-defined]
        elif isinstance(storage, str):
            storage = heartbeat_storage(storage, heartbeat_interval)
        study = create_study(*args, storage=storage, **kwargs)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            optuna.storages.fail_stale_trials(study)
        return study

    optuna.create_study = create_with_heartbeats  # type: ignore[assignment]
    try:
        yield
    finally:
        optuna.create_study = create_study
