"""Atomic saves: a model zip, a VecNormalize file or a replay buffer is written to a temporary file in the same
folder, then renamed over the old one, so a process killed while saving leaves the previous file intact, never a
half-written one.

SB3 writes all three in place (``BaseAlgorithm.save`` through ``save_to_zip_file``, ``VecNormalize.save`` with
``pickle.dump``, ``OffPolicyAlgorithm.save_replay_buffer`` through ``save_to_pkl``), and rl-zoo3's checkpoints and
final saves go through them. :func:`install_atomic_saves` replaces them with atomic versions; the command line
(``python -m sb3_pgx train``) installs them before training.
"""

from __future__ import annotations

import io
import os
import pathlib
import pickle
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

_installed = False


@contextmanager
def replacing(path: pathlib.Path) -> Iterator[pathlib.Path]:
    """A temporary path beside ``path`` (same suffix) to write to; on success it is flushed to disk and renamed over
    ``path``, on failure removed."""
    temporary = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield temporary
        with open(temporary, "rb+") as written:
            os.fsync(written.fileno())
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def atomic_path_saver(save: Callable[..., None], suffix: str) -> Callable[..., None]:
    """``save`` (SB3's ``save_to_zip_file`` or ``save_to_pkl``: a target path or open file first) writing a path
    atomically; an open file is passed on as it is. SB3 adds ``suffix`` to a path without one, and so does this."""

    def atomic_save(target: str | pathlib.Path | io.BufferedIOBase, *args: Any, **kwargs: Any) -> None:
        if not isinstance(target, (str, os.PathLike)):
            save(target, *args, **kwargs)
            return
        path = pathlib.Path(target)
        path = path if path.suffix else path.with_suffix(suffix)
        path.parent.mkdir(parents=True, exist_ok=True)
        with replacing(path) as temporary:
            save(temporary, *args, **kwargs)

    atomic_save.__wrapped__ = save  # type: ignore[attr-defined]
    return atomic_save


def atomic_vecnormalize_save(self: Any, save_path: str | pathlib.Path) -> None:
    """``VecNormalize.save`` written atomically: pickle the normaliser (its envs left out, as SB3 does) and rename."""
    with replacing(pathlib.Path(save_path)) as temporary, open(temporary, "wb") as file:
        pickle.dump(self, file)


def install_atomic_saves() -> None:
    """Make SB3's model, VecNormalize and replay-buffer saves atomic in this process (idempotent)."""
    global _installed
    if _installed:
        return
    import stable_baselines3.common.base_class as base_class
    import stable_baselines3.common.off_policy_algorithm as off_policy_algorithm
    from stable_baselines3.common.vec_env import VecNormalize

    base_class.save_to_zip_file = atomic_path_saver(base_class.save_to_zip_file, ".zip")  # type: ignore[assignment]
    off_policy_algorithm.save_to_pkl = atomic_path_saver(off_policy_algorithm.save_to_pkl, ".pkl")  # type: ignore[assignment]
    VecNormalize.save = atomic_vecnormalize_save  # type: ignore[method-assign]
    _installed = True
