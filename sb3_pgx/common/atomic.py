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


def atomic_zip_saver(save: Callable[..., None]) -> Callable[..., None]:
    """``save_to_zip_file`` that writes a path (not an open file) atomically; SB3 adds ``.zip`` to a path without
    a suffix, and so does this."""

    def save_to_zip_file(save_path: str | pathlib.Path | io.BufferedIOBase, *args: Any, **kwargs: Any) -> None:
        if not isinstance(save_path, (str, os.PathLike)):
            save(save_path, *args, **kwargs)
            return
        path = pathlib.Path(save_path)
        path = path if path.suffix else path.with_suffix(".zip")
        path.parent.mkdir(parents=True, exist_ok=True)
        with replacing(path) as temporary:
            save(temporary, *args, **kwargs)

    save_to_zip_file.__wrapped__ = save  # type: ignore[attr-defined]
    return save_to_zip_file


def atomic_pickle_saver(save: Callable[..., None]) -> Callable[..., None]:
    """``save_to_pkl`` that writes a path (not an open file) atomically; SB3 adds ``.pkl`` to a path without a
    suffix, and so does this."""

    def save_to_pkl(path: str | pathlib.Path | io.BufferedIOBase, obj: Any, verbose: int = 0) -> None:
        if not isinstance(path, (str, os.PathLike)):
            save(path, obj, verbose)
            return
        target = pathlib.Path(path)
        target = target if target.suffix else target.with_suffix(".pkl")
        target.parent.mkdir(parents=True, exist_ok=True)
        with replacing(target) as temporary:
            save(temporary, obj, verbose)

    save_to_pkl.__wrapped__ = save  # type: ignore[attr-defined]
    return save_to_pkl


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

    base_class.save_to_zip_file = atomic_zip_saver(base_class.save_to_zip_file)  # type: ignore[assignment]
    off_policy_algorithm.save_to_pkl = atomic_pickle_saver(off_policy_algorithm.save_to_pkl)  # type: ignore[assignment]
    VecNormalize.save = atomic_vecnormalize_save  # type: ignore[method-assign]
    _installed = True
