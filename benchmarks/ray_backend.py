"""Run a grid's cells as Ray tasks (``benchmarks/run.py --backend ray``), so that a study spreads over a cluster.

Each cell is one Ray task that asks for ``--threads`` CPUs, so Ray's scheduler places as many runs on a machine as
it has CPUs. The task trains in a temporary folder of whichever node runs it, then returns what a run record needs
(the training log, rl-zoo3's ``evaluations.npz``, ``config.yml``, ``args.yml`` and SB3's ``progress.csv``, the CPU
seconds of the training process, the node's load while it trained and its CPU count); the driver writes these into
the run folder, so records are made where the driver is, exactly as for local runs. Models and monitor files stay
on the node and are deleted with its temporary folder.

Paths in the train command are made relative to the repository (``grid.portable_args``), and the task runs in the
repository's root: with ``--ray-address`` (a running cluster) Ray ships this checkout to the nodes as the job's
working directory; without it a local Ray instance with ``--jobs`` CPUs starts and runs the tasks here.
"""

from __future__ import annotations

import gzip
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import grid

#: files of a run folder that a record is made from (relative glob patterns)
KEPT = ("*/*_[0-9]*/evaluations.npz", "*/*_[0-9]*/progress.csv", "*/*_[0-9]*/*/config.yml", "*/*_[0-9]*/*/args.yml")
LOAD_SAMPLE_EVERY = 30.0  # seconds


def start(address: str | None, cpus: int) -> None:
    """Connect to the Ray cluster at ``address`` (shipping this checkout to it), or start a local instance."""
    import ray

    if ray.is_initialized():
        return
    if address:
        excludes = ["benchmarks/logs/", ".git/", "docs/_build/", "*.zip"]
        ray.init(address=address, runtime_env={"working_dir": str(grid.REPO), "excludes": excludes})
    else:
        ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)


def train_cell(command: list[str], folder_name: str, env: dict[str, str], local_root: str) -> dict[str, Any]:
    """The body of a Ray task: run the train ``command`` in a temporary run folder, return what the driver needs."""
    root = Path(local_root) if Path(local_root).is_dir() else Path.cwd()
    with tempfile.TemporaryDirectory(prefix="sb3_pgx_cell_") as tmp:
        folder = Path(tmp) / folder_name
        folder.mkdir()
        argv = grid.portable_args(command)
        argv[0] = sys.executable  # this node's interpreter
        argv[argv.index("-f") + 1] = str(folder)
        before = grid.children_cpu_seconds()  # a worker runs one task at a time: the growth is this run's
        loads, last_sample = [os.getloadavg()[0]], time.monotonic()
        with (folder / grid.LOG_FILE).open("wb") as log:
            process = subprocess.Popen(
                argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, cwd=root, env=env, start_new_session=True
            )
            try:
                while process.poll() is None:
                    time.sleep(1.0)
                    if time.monotonic() - last_sample >= LOAD_SAMPLE_EVERY:
                        loads.append(os.getloadavg()[0])
                        last_sample = time.monotonic()
            except KeyboardInterrupt:  # ray.cancel: stop the training process group too, not only this worker
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
                raise
        loads.append(os.getloadavg()[0])
        files = {str(path.relative_to(folder)): path.read_bytes() for pattern in KEPT for path in folder.glob(pattern)}
        algo = argv[argv.index("--algo") + 1]
        return {
            "exit_code": process.returncode,
            "cpu_seconds": grid.children_cpu_seconds() - before,
            "trained_timesteps": grid.trained_timesteps(grid.experiment_dir(folder, algo)),
            "load_samples": loads,
            "cpu_count": grid.usable_cpus(),
            "log": gzip.compress((folder / grid.LOG_FILE).read_bytes()),
            "files": files,
        }


@dataclass
class RayRun:
    """A cell running as a Ray task, polled like a ``subprocess.Popen`` by the runner's loop."""

    folder: Path
    log: Any  # the run folder's open train.log
    ref: Any  # the task's ray.ObjectRef
    returncode: int | None = None
    result: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def submit(cls, command: list[str], folder: Path, log: Any, env: dict[str, str], threads: int) -> RayRun:
        import ray

        task = ray.remote(num_cpus=max(threads, 1), max_retries=0)(train_cell)
        return cls(folder, log, task.remote(command, folder.name, env, str(grid.REPO)))

    def poll(self) -> int | None:
        """``None`` while the task runs; then its exit code, after writing its files into the run folder."""
        import ray

        if self.returncode is not None:
            return self.returncode
        ready, _ = ray.wait([self.ref], timeout=0)
        if not ready:
            return None
        try:
            self.result = ray.get(self.ref)
        except Exception as error:  # the task failed or was cancelled: the run fails with the reason in its log
            self.log.write(f"Ray task failed: {error}\n".encode())
            self.returncode = 1
            return self.returncode
        self.log.write(gzip.decompress(self.result["log"]))
        for name, data in self.result["files"].items():
            path = self.folder / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        self.returncode = int(self.result["exit_code"])
        return self.returncode

    def stop(self) -> int:
        """Cancel the task (Ctrl-C or ``kill`` of the runner): Ray interrupts it, and it kills its training process."""
        import ray

        ray.cancel(self.ref)
        self.returncode = 130
        return self.returncode
