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
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, suppress
from typing import Any

import optuna
from optuna.storages import BaseStorage, JournalStorage, RDBStorage
from optuna.storages._heartbeat import BaseHeartbeat
from optuna.storages.journal import JournalFileBackend
from optuna.study import MaxTrialsCallback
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


def fail_stale_trials(study: optuna.Study) -> None:
    """Optuna's ``fail_stale_trials`` (experimental in Optuna; its warning is silenced here)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        optuna.storages.fail_stale_trials(study)


def settle_running_trials(study: optuna.Study, max_trials: int | None, counted: Sequence[TrialState]) -> None:
    """Fail the stale trials of ``study``; if its RUNNING trials would still make rl-zoo3 stop at ``max_trials``
    although fewer are finished, wait one grace period and fail the stale ones again.

    rl-zoo3 counts RUNNING trials towards ``--max-total-trials`` (when a worker opens the study and after each of its
    trials), so a worker killed moments ago would still count; after a grace period its trial is stale for sure,
    while a live worker's has had a heartbeat."""
    fail_stale_trials(study)
    if max_trials is None:
        return
    finished = [state for state in counted if state != TrialState.RUNNING]
    n_finished = len(study.get_trials(deepcopy=False, states=finished))
    n_running = len(study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)))
    if TrialState.RUNNING in counted and n_running and n_finished < max_trials <= n_finished + n_running:
        storage = study._storage
        time.sleep(getattr(storage, "grace_period", None) or 2 * (storage.get_heartbeat_interval() or 0))  # type: ignore[attr-defined]
        fail_stale_trials(study)


@contextmanager
def studies_with_heartbeats(heartbeat_interval: int, max_trials: int | None = None) -> Iterator[None]:
    """While in the block, ``optuna.create_study`` (which rl-zoo3's tuning calls with the ``--storage`` text) opens
    the storage with heartbeats, and the study's stale trials are failed (:func:`settle_running_trials`) before
    rl-zoo3 counts the trials towards ``max_trials`` (``--max-total-trials``): when it opens the study and in
    Optuna's ``MaxTrialsCallback``. A dead worker's trial then counts neither as running nor as finished."""
    create_study = optuna.create_study
    max_trials_callback = MaxTrialsCallback.__call__
    zoo_counts = (TrialState.COMPLETE, TrialState.RUNNING, TrialState.PRUNED)  # what rl-zoo3 counts

    def create_with_heartbeats(*args: Any, storage: Any = None, **kwargs: Any) -> optuna.Study:
        if isinstance(storage, JournalStorage) and not isinstance(storage, BaseHeartbeat):
            storage = heartbeat_storage(storage._backend._file_path, heartbeat_interval)  # type: ignore[attr-defined]
        elif isinstance(storage, str):
            storage = heartbeat_storage(storage, heartbeat_interval)
        study = create_study(*args, storage=storage, **kwargs)
        settle_running_trials(study, max_trials, zoo_counts)
        return study

    def count_after_settling(self: MaxTrialsCallback, study: optuna.Study, trial: FrozenTrial) -> None:
        counted = tuple(state for state in TrialState if self._states is None or state in self._states)
        settle_running_trials(study, self._n_trials, counted)
        max_trials_callback(self, study, trial)

    optuna.create_study = create_with_heartbeats  # type: ignore[assignment]
    MaxTrialsCallback.__call__ = count_after_settling  # type: ignore[method-assign]
    try:
        yield
    finally:
        optuna.create_study = create_study
        MaxTrialsCallback.__call__ = max_trials_callback  # type: ignore[method-assign]
