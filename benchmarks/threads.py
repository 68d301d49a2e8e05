"""Torch threads for small networks on CPU: ``train`` with torch's default thread count against ``--num-threads 1``.

Runs ``python -m sb3_pgx train`` on each algorithm's bundled hyperparameters (MLP policies), once with the threads
torch picks by itself and once with one thread, for a short budget that includes several updates. The two settings
alternate (and swap order every repeat) so that drifting machine load falls on both alike; it is meant for an idle
machine, and the load average before every run is recorded. Reports wall and CPU seconds of the whole command (what
a user waits for, import and environment creation included) and the ratio of medians.

The "default" setting is ``--num-threads -1`` with ``OMP_NUM_THREADS``, ``MKL_NUM_THREADS`` and
``OPENBLAS_NUM_THREADS`` removed from the environment: what torch chooses on its own (rl-zoo3's default).

    python benchmarks/threads.py --repeats 2 --out benchmarks/results/threads.md
    python benchmarks/threads.py --busy 1 --algos ppg npg ppo_kfold ddpg --out benchmarks/results/threads_busy.md

``--busy N`` keeps N other processes spinning on the CPU meanwhile: a machine where something else runs too (a
second training run, a test suite, a browser).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from measurement import machine_line, publish

#: (zoo key, env id, timesteps): each budget covers several updates of the bundled entry (MLP policies only).
CASES: tuple[tuple[str, str, int], ...] = (
    ("ppg", "LunarLander-v3", 32768),
    ("ppo_kl", "LunarLander-v3", 32768),
    ("npg", "LunarLander-v3", 10240),
    ("vpg", "LunarLander-v3", 10240),
    ("acktr", "LunarLander-v3", 10000),
    ("ppo_kfold", "Hopper-v5", 4096),
    ("trpo_kfold", "Hopper-v5", 6144),
    ("npg_kfold", "Hopper-v5", 10000),
    ("ddpg", "PathFollowing-v0", 3000),
    ("ppo", "PathFollowing-v0", 8192),
)

THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")

#: the two settings compared: label -> extra command-line arguments
SETTINGS = {"default": ["--num-threads", "-1"], "1 thread": ["--num-threads", "1"]}


def torch_default_threads() -> int:
    """How many intra-op threads torch uses when nothing sets them (fresh interpreter, thread variables removed)."""
    out = subprocess.run(
        [sys.executable, "-c", "import torch; print(torch.get_num_threads())"],
        capture_output=True,
        text=True,
        check=True,
        env=clean_environment(),
    )
    return int(out.stdout.strip())


def clean_environment() -> dict[str, str]:
    """This process's environment without the variables that cap torch's/OpenMP's thread count."""
    return {key: value for key, value in os.environ.items() if key not in THREAD_VARIABLES}


def run_once(algo: str, env_id: str, steps: int, extra: list[str], folder: Path, log: Path) -> dict[str, float]:
    """Wall and CPU seconds of one ``train`` command (CPU time of the child process and everything it started)."""
    command = [sys.executable, "-m", "sb3_pgx", "train", "--algo", algo, "--env", env_id, "-n", str(steps)]
    command += ["--seed", "0", "--eval-freq", "-1", "-f", str(folder), *extra]
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    with log.open("a") as out:
        subprocess.run(command, stdout=out, stderr=subprocess.STDOUT, check=True, env=clean_environment())
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": wall, "cpu": cpu, "load": load}


BUSY_LOOP = "while True: pass"


def start_busy(count: int) -> list[subprocess.Popen]:
    """``count`` processes that keep one CPU core each busy until killed."""
    return [subprocess.Popen([sys.executable, "-c", BUSY_LOOP]) for _ in range(count)]


Samples = dict[tuple[str, str, int], dict[str, list[dict[str, float]]]]


def measure(cases: list[tuple[str, str, int]], repeats: int) -> Samples:
    """Every case under both settings, ``repeats`` times; the order of the settings swaps every repeat."""
    samples: Samples = {case: {label: [] for label in SETTINGS} for case in cases}
    with tempfile.TemporaryDirectory(prefix="threads_") as tmp:
        log = Path(tmp) / "train.log"
        for repeat in range(repeats):
            for case in cases:
                order = list(SETTINGS) if repeat % 2 == 0 else list(reversed(SETTINGS))
                for label in order:
                    sample = run_once(*case, SETTINGS[label], Path(tmp) / "logs", log)
                    samples[case][label].append(sample)
                    print(
                        f"[{repeat + 1}/{repeats}] {case[0]:<10} {case[1]:<17} {label:<8} "
                        f"wall {sample['wall']:6.1f} s  cpu {sample['cpu']:6.1f} s  load {sample['load']:.2f}",
                        flush=True,
                    )
    return samples


def table(samples: Samples) -> list[str]:
    """Markdown rows: medians per setting and the ratio default / 1 thread (> 1 means one thread is faster)."""
    lines = [
        "| algorithm | env | steps | wall, default (s) | wall, 1 thread (s) | default / 1 thread "
        "| CPU, default (s) | CPU, 1 thread (s) |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    ratios = []
    for (algo, env_id, steps), by_setting in samples.items():
        median = {
            label: {key: statistics.median(s[key] for s in runs) for key in ("wall", "cpu")}
            for label, runs in by_setting.items()
        }
        ratio = median["default"]["wall"] / median["1 thread"]["wall"]
        ratios.append(ratio)
        lines.append(
            f"| `{algo}` | {env_id} | {steps} | {median['default']['wall']:.1f} | {median['1 thread']['wall']:.1f} "
            f"| {ratio:.2f}x | {median['default']['cpu']:.1f} | {median['1 thread']['cpu']:.1f} |"
        )
    lines += ["", f"Median over algorithms of default / 1 thread (wall): **{statistics.median(ratios):.2f}x**."]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2, help="runs per setting and algorithm (default 2)")
    parser.add_argument("--algos", nargs="+", help="only these zoo keys (default: all)")
    parser.add_argument("--out", type=Path, help="also write the markdown report to this file")
    parser.add_argument("--busy", type=int, default=0, help="other CPU-bound processes running meanwhile (default 0)")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    if args.busy < 0:
        parser.error("--busy must be >= 0")
    cases = [case for case in CASES if not args.algos or case[0] in args.algos]
    if not cases:
        parser.error(f"--algos: none of {args.algos} is measured here; choose from {[c[0] for c in CASES]}")

    default_threads = torch_default_threads()
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    busy = start_busy(args.busy)
    try:
        samples = measure(cases, args.repeats)
    finally:
        for process in busy:
            process.kill()
            process.wait()
    loads = [s["load"] for by_setting in samples.values() for runs in by_setting.values() for s in runs]
    beside = f", with {args.busy} other CPU-bound process(es) running" if args.busy else ", idle machine"
    lines = [
        f"# Torch threads for small networks on CPU{beside}",
        "",
        "`python -m sb3_pgx train --algo ALGO --env ENV -n STEPS --seed 0 --eval-freq -1` with `--num-threads -1` "
        f"(torch's own choice, rl-zoo3's default: {default_threads} threads on this machine) against `--num-threads 1`; "
        "thread environment variables removed. Bundled hyperparameters (MLP policies). "
        f"Median of {args.repeats} run(s) per cell, settings alternated; wall and CPU seconds of the whole command"
        + (f"; {args.busy} `python -c '{BUSY_LOOP}'` process(es) spin meanwhile." if args.busy else "."),
        "",
        *table(samples),
        "",
        machine_line(f"load average before each run {min(loads):.2f}–{max(loads):.2f}; started {started}"),
    ]
    return publish(lines, "threads.py", argv, args.out)


if __name__ == "__main__":
    sys.exit(main())
