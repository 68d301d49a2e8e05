"""End-to-end check of the benchmark harness (benchmarks/run.py + benchmarks/report.py) on a tiny grid."""

from __future__ import annotations

import argparse
import importlib
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
import yaml

from sb3_pgx.samplers import SAMPLERS, SearchBound, bounded_sampler, zoo_sampler
from tests.zoo import zoo_model

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
TIMEOUT = 120  # seconds per subprocess; the whole test takes ~10 s


def run_script(script: str, *args: str) -> subprocess.CompletedProcess:
    result = subprocess.run(
        [sys.executable, str(BENCHMARKS / script), *args], capture_output=True, text=True, timeout=TIMEOUT, check=False
    )
    assert result.returncode == 0, f"{script} failed:\n{result.stdout}\n{result.stderr}"
    return result


def sb3_stdout(updates: list[dict]) -> str:
    """What SB3's stdout logger prints for these updates (one table of ``{"section/key": value}`` per dump)."""
    import io

    from stable_baselines3.common.logger import HumanOutputFormat, Logger

    stream = io.StringIO()
    logger = Logger(folder=None, output_formats=[HumanOutputFormat(stream)])
    for step, update in enumerate(updates):
        for key, value in update.items():
            logger.record(key, value)
        logger.dump(step)
    return stream.getvalue()


def benchmark_module(name: str) -> ModuleType:
    """Import one of the benchmark scripts (benchmarks/ is a folder of scripts, not a package). The folder stays on
    ``sys.path``: the scripts import one another, some of them inside functions."""
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    return importlib.import_module(name)


def write_finished_run(
    folder: Path,
    label: str,
    env: str,
    seed: int,
    returns: tuple,
    record: dict | None = None,
    log: str = "",
    config: dict | None = None,
) -> None:
    """A run folder as benchmarks/run.py leaves a finished run: run.json, done.json, train.log, evaluations.npz
    (one evaluation every 50k steps with these mean returns) and, given ``config``, rl-zoo3's config.yml."""
    import numpy as np

    grid = benchmark_module("grid")
    spec = grid.RunSpec(label, env, seed)
    run_folder = folder / spec.run_id
    exp_dir = run_folder / "algo" / f"{env}_1"
    exp_dir.mkdir(parents=True)
    results = np.array([[value, value] for value in returns])
    np.savez(exp_dir / "evaluations.npz", timesteps=50_000 * np.arange(1, len(returns) + 1), results=results)
    if config is not None:
        (exp_dir / env).mkdir()
        (exp_dir / env / "config.yml").write_text(yaml.safe_dump(config))
    grid.write_json(run_folder / grid.RUN_FILE, spec.to_dict())  # what the runner writes at start ...
    done = {**spec.to_dict(), "run_id": spec.run_id, "status": "done", **(record or {})}
    grid.write_json(run_folder / grid.DONE_FILE, done)  # ... and at the end
    (run_folder / grid.LOG_FILE).write_text(log)


def collect_records(logs: Path, records_dir: Path) -> None:
    """The run records of every grid under ``logs`` (benchmarks/records.py collect)."""
    records = benchmark_module("records")
    for folder in sorted(path for path in logs.iterdir() if path.is_dir()):
        records.collect(folder.name, logs, records_dir)


def test_runner_and_report_end_to_end(tmp_path: Path) -> None:
    logs, out = tmp_path / "logs", tmp_path / "results"
    grid_args = ["--name", "tiny", "--algos", "ppg", "--envs", "CartPole-v1", "--seeds", "0", "--logs", str(logs)]
    grid_args += ["--n-timesteps", "1500", "--eval-freq", "500", "--eval-episodes", "2", "--jobs", "1"]

    run_script("run.py", *grid_args, "--after-run", "random_scores.py --help")
    run_folder = logs / "tiny" / "ppg_CartPole-v1_s0"
    assert "usage: random_scores.py" in (run_folder / "after_run.log").read_text()  # run after the run, in its folder
    done = json.loads((run_folder / "done.json").read_text())
    assert (done["algo"], done["env"], done["seed"], done["exit_code"]) == ("ppg", "CartPole-v1", 0, 0)
    assert done["n_timesteps"] == 1500 and done["trained_timesteps"] >= 1500
    assert done["steps_per_second"] > 0 and done["n_evaluations"] >= 2
    assert 0 < done["cpu_seconds"] < 4 * done["wall_seconds"]  # the child's own CPU time (1 torch thread)
    assert done["cpu_count"] == benchmark_module("run").usable_cpus() and done["load_average"]["samples"] >= 1
    assert 0 <= done["load_average"]["mean"] <= done["load_average"]["max"]
    assert "--eval-freq 500" in done["command"] and not (run_folder / "train.log").exists()
    from importlib import metadata

    # the installed distribution's version: "2.13.0+cpu" for the CPU build, "2.13.0" for PyPI's CUDA build
    assert done["software"]["torch"] == metadata.version("torch") and done["software"]["sb3-pgx"] != "not installed"
    assert "Loading hyperparameters from" in benchmark_module("grid").read_log(run_folder)  # from train.log.gz
    assert list(run_folder.glob("ppg/CartPole-v1_*/evaluations.npz"))
    assert list(run_folder.glob("ppg/CartPole-v1_*/0.monitor.csv"))
    progress = next(run_folder.glob("ppg/CartPole-v1_*/progress.csv")).read_text().splitlines()
    assert "train/phase_iteration" in progress[0].split(",") and len(progress) > 1  # SB3's logger output, as CSV

    # resumable: a finished run is skipped, not retrained
    again = run_script("run.py", *grid_args)
    assert "1 done (skipped), 0 to run" in again.stdout
    assert json.loads((run_folder / "done.json").read_text()) == done

    records = tmp_path / "records"
    report_args = ["--name", "tiny", "--logs", str(logs), "--records", str(records), "--out", str(out), "--reference", "ppg"]
    run_script("report.py", *report_args)
    assert (records / "tiny" / "ppg_CartPole-v1_s0.json").is_file()  # the report reads the run's record
    markdown = (out / "tiny.md").read_text()
    assert "## CartPole-v1" in markdown
    row = next(line for line in markdown.splitlines() if line.startswith("| ppg | 1 | "))
    header = next(line for line in markdown.splitlines() if line.startswith("| algo |"))
    cpu_speed = row.split(" | ")[header.split(" | ").index("steps/CPU-s")]
    assert float(cpu_speed) == pytest.approx(done["trained_timesteps"] / done["cpu_seconds"], rel=0.01)
    assert "benchmarks/run.py --name tiny" in markdown
    png = out / "tiny_CartPole-v1.png"
    assert png.is_file() and png.read_bytes().startswith(b"\x89PNG")

    # a STOP file created while a run is in flight: that run finishes and is kept, the queued one never starts, and
    # the exit code says the grid is not complete
    more = [*grid_args[:8], "1", "2", *grid_args[8:]]  # seeds 0 1 2, one at a time
    in_flight = logs / "tiny" / "ppg_CartPole-v1_s1" / "run.json"
    with subprocess.Popen(
        [sys.executable, str(BENCHMARKS / "run.py"), *more], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    ) as grid_process:
        deadline = time.monotonic() + TIMEOUT
        while not in_flight.exists() and grid_process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        (logs / "tiny" / "STOP").touch()
        stopped_output = grid_process.communicate(timeout=TIMEOUT)[0]
    assert grid_process.returncode == 3, stopped_output
    assert "starting none of the 1 queued run(s), waiting for 1" in stopped_output
    assert json.loads((logs / "tiny" / "ppg_CartPole-v1_s1" / "done.json").read_text())["status"] == "done"
    assert not (logs / "tiny" / "ppg_CartPole-v1_s2").exists()

    # a STOP file present at start: nothing starts
    stopped = subprocess.run(
        [sys.executable, str(BENCHMARKS / "run.py"), *more], capture_output=True, text=True, timeout=TIMEOUT
    )
    assert stopped.returncode == 3, stopped.stdout + stopped.stderr
    assert "2 done (skipped), 1 to run" in stopped.stdout
    assert "starting none of the 1 queued run(s), waiting for 0" in stopped.stdout
    assert not (logs / "tiny" / "ppg_CartPole-v1_s2").exists()

    # a fresh checkout has the run records, not the logs: a recorded run counts as done
    (logs / "tiny" / "STOP").unlink()
    shutil.rmtree(logs / "tiny")
    planned = run_script("run.py", *grid_args, "--records", str(records), "--dry-run")
    assert planned.stdout.startswith("# skip (done): "), planned.stdout  # the dry run plans what the run does
    resumed = run_script("run.py", *grid_args, "--records", str(records))
    assert "1 done (skipped), 0 to run" in resumed.stdout and not (logs / "tiny" / "ppg_CartPole-v1_s0").exists()


def test_a_running_runs_progress_says_about_how_long_it_has_left(tmp_path: Path, monkeypatch) -> None:
    import os
    import types

    import numpy as np

    run, grid = benchmark_module("run"), benchmark_module("grid")
    # 100 s after the run's start, 20 s after its evaluation at 250 steps was written
    monkeypatch.setattr(run, "time", types.SimpleNamespace(monotonic=lambda: 1100.0, time=lambda: 5000.0))
    spec = grid.RunSpec("ppg", "CartPole-v1", 0)
    folder = tmp_path / spec.run_id
    active = run.ActiveRun(spec, folder, [], None, None, "", started=1000.0)  # type: ignore[arg-type]

    def budget(steps: int | None) -> argparse.Namespace:  # what the study or -n asks (None: the entry's)
        return argparse.Namespace(budget={}, n_timesteps=steps)

    assert run.latest_eval(active, budget(1000)) == "no evaluation yet"
    exp_dir = folder / "ppg" / "CartPole-v1_1"
    exp_dir.mkdir(parents=True)
    np.savez(exp_dir / "evaluations.npz", timesteps=[250], results=[[9.0, 11.0]])
    os.utime(exp_dir / "evaluations.npz", (4980.0, 4980.0))
    # 250 steps in 80 s: the 750 left take 240 s, 20 of which have passed
    assert run.latest_eval(active, budget(1000)) == "last eval @ 250 steps: 10.0, about 3m40s left"
    assert run.latest_eval(active, budget(250)) == "last eval @ 250 steps: 10.0"  # (its last evaluation)
    assert run.latest_eval(active, budget(None)) == "last eval @ 250 steps: 10.0"  # no budget known
    (exp_dir / "CartPole-v1").mkdir()
    (exp_dir / "CartPole-v1" / "config.yml").write_text("n_timesteps: 1000.0\n")
    assert run.latest_eval(active, budget(None)).endswith("about 3m40s left")  # the entry's budget, from rl-zoo3's config.yml


def test_a_failing_after_run_script_names_itself_and_its_log(tmp_path: Path) -> None:
    run = benchmark_module("run")
    args = argparse.Namespace(after_run="random_scores.py --episodes", threads=1)
    problem = run.run_after(tmp_path, args)  # --episodes without its value: argparse exits 2
    assert problem == "after-run script random_scores.py exited with 2 (see after_run.log)"
    assert "error: argument --episodes" in (tmp_path / "after_run.log").read_text()
    assert run.run_after(tmp_path, argparse.Namespace(after_run="random_scores.py --help", threads=1)) == ""


def test_a_grid_runs_the_after_run_step_beside_its_runs_and_retries_only_that_step(tmp_path: Path) -> None:
    """The after-run step runs as its own process once a run has trained (its slot stays taken, so no more processes
    than --jobs); when it fails the run is failed with the step's problem, and the next invocation runs only the
    step again."""
    grid = benchmark_module("grid")
    logs = tmp_path / "logs"
    grid_args = ["--name", "tiny", "--algos", "ppg", "--envs", "CartPole-v1", "--seeds", "0", "1", "--logs", str(logs)]
    grid_args += ["--n-timesteps", "600", "--eval-freq", "300", "--eval-episodes", "1", "--jobs", "1"]
    failing = [sys.executable, str(BENCHMARKS / "run.py"), *grid_args, "--after-run", "random_scores.py --episodes"]
    first = subprocess.run(failing, capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert first.returncode == 1, first.stdout + first.stderr
    assert first.stdout.count("after   ppg CartPole-v1") == 2  # each run's step, after its training
    for seed in (0, 1):
        folder = logs / "tiny" / f"ppg_CartPole-v1_s{seed}"
        failed = grid.read_json(folder / grid.FAILED_FILE)
        assert failed["problem"] == "after-run script random_scores.py exited with 2 (see after_run.log)"
        assert failed["trained_timesteps"] >= 600 and failed["cpu_seconds"] > 0
    # one slot: the second run starts once the first one's step has ended
    assert first.stdout.index("FAILED  ppg CartPole-v1 s0") < first.stdout.index("start   ppg CartPole-v1 s1")
    assert "(see " + str(logs / "tiny" / "ppg_CartPole-v1_s0" / "after_run.log") in first.stdout
    started = grid.read_json(logs / "tiny" / "ppg_CartPole-v1_s0" / grid.FAILED_FILE)["started_at"]
    # the step fails again: the trained runs are kept, not trained again
    again = subprocess.run(failing, capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert "0 to run" in again.stdout and again.stdout.count("its after-run step failed; see") == 2, again.stdout
    assert grid.read_json(logs / "tiny" / "ppg_CartPole-v1_s0" / grid.FAILED_FILE)["started_at"] == started
    second = run_script("run.py", *grid_args, "--after-run", "random_scores.py --help")
    assert second.stdout.count("done (trained before, not retrained)") == 2
    assert "0 to run" in second.stdout


def test_after_run_steps_need_the_local_backend() -> None:
    args = ["--name", "g", "--algos", "ppg", "--envs", "CartPole-v1", "--backend", "ray", "--dry-run"]
    command = [sys.executable, str(BENCHMARKS / "run.py"), *args, "--after-run", "path_following.py evaluate-run"]
    refused = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert refused.returncode == 2 and "--after-run needs the local backend" in refused.stderr


def test_a_run_whose_after_run_step_failed_gets_that_step_again_not_a_retraining(tmp_path: Path) -> None:
    run, grid = benchmark_module("run"), benchmark_module("grid")
    trained, untrained = grid.RunSpec("a", "CartPole-v1", 0), grid.RunSpec("a", "CartPole-v1", 1)
    args = argparse.Namespace(after_run="random_scores.py --help", threads=1, logs=tmp_path, name="g")
    for spec, problem in ((trained, "after-run script x.py exited with 1 (see after_run.log)"), (untrained, "exit code 1")):
        folder = grid.run_dir(tmp_path, "g", spec)
        folder.mkdir(parents=True)
        grid.write_json(folder / grid.FAILED_FILE, {**spec.to_dict(), "status": "failed", "problem": problem, "log_tail": []})
    run.retry_after_runs([trained, untrained], args)
    done = grid.read_json(grid.run_dir(tmp_path, "g", trained) / grid.DONE_FILE)
    assert done["status"] == "done" and done["problem"] == "" and "log_tail" not in done
    assert grid.run_status(grid.run_dir(tmp_path, "g", trained)) == "done"
    assert grid.run_status(grid.run_dir(tmp_path, "g", untrained)) == "failed"  # training failed: trained again later
    args.after_run = "random_scores.py --episodes"  # the step fails again: the run stays failed
    folder = grid.run_dir(tmp_path, "g", untrained)
    grid.write_json(folder / grid.FAILED_FILE, {"status": "failed", "problem": "after-run script y.py exited with 2"})
    run.retry_after_runs([untrained], args)
    assert grid.run_status(folder) == "failed"


def test_runner_refuses_more_threads_than_cores_unless_told() -> None:
    run = benchmark_module("run")
    assert run.oversubscription(jobs=2, threads=1, cpus=2) == ""
    assert run.oversubscription(jobs=2, threads=2, cpus=2) == "--jobs 2 x 2 thread(s) per run = 4 threads on 2 CPU(s)"
    assert run.oversubscription(jobs=2, threads=0, cpus=4) != ""  # threads <= 0: torch's default, one per CPU
    assert run.oversubscription(jobs=1, threads=0, cpus=4) == ""
    base = ["--name", "g", "--algos", "ppg", "--envs", "CartPole-v1", "--threads", "1"]
    too_many = ["--jobs", str(run.usable_cpus() + 1)]
    with pytest.raises(SystemExit):
        run.parse_args([*base, *too_many])
    assert run.parse_args([*base, *too_many, "--oversubscribe"])[0].oversubscribe
    assert run.parse_args([*base, *too_many, "--dry-run"])[0].dry_run  # printing the commands runs nothing
    assert run.load_summary([]) is None
    assert run.load_summary([1.0, 2.0, 3.5]) == {"mean": 2.17, "max": 3.5, "samples": 3}


def test_records_of_older_runs_read_what_sb3_printed_and_kl_trace_reads_records() -> None:
    """A run made before progress.csv: its record's train/* scalars are SB3's printed tables parsed back into the
    values that were logged (tables without train/* keys skipped); kl_trace.py reads them from the record."""
    records, kl_trace = benchmark_module("records"), benchmark_module("kl_trace")

    logged = [(2048, 0.0123, 1.0), (4096, 0.004, 2.0), (6144, 0.05, 1.0)]
    keys = ("time/total_timesteps", "train/kl", "train/kl_coef")
    updates = [{"rollout/ep_rew_mean": -3.5, **dict(zip(keys, row)), "train/kl_target": 0.01} for row in logged]
    text = sb3_stdout([{"eval/mean_reward": 1.0, "time/total_timesteps": 1000}, *updates])
    train = records.read_printed_train("Loading hyperparameters\n" + text)
    assert sorted(train) == ["time/total_timesteps", "train/kl", "train/kl_coef", "train/kl_target"]
    trace = kl_trace.kl_trace(train)
    assert trace["timesteps"].tolist() == [s for s, _, _ in logged]
    assert trace["kl"].tolist() == [k for _, k, _ in logged]
    assert trace["kl_coef"].tolist() == [b for _, _, b in logged]
    # only 0.0123 lies in [0.01/1.5, 0.015]
    assert kl_trace.in_band(trace) == 1 / 3


def test_runner_variant_with_hyperparameter_overrides(tmp_path: Path) -> None:
    """--variant picks the zoo algo and file, --params overrides that label's hyperparameters (and only its)."""
    logs = tmp_path / "logs"
    conf = Path(__file__).resolve().parents[1] / "hyperparams" / "ppo_kfold.yml"
    grid_args = ["--name", "kf", "--algos", "k1", "k3", "--envs", "CartPole-v1", "--seeds", "0", "--logs", str(logs)]
    grid_args += ["--variant", f"k1=ppo_kfold:{conf}", f"k3=ppo_kfold:{conf}"]
    grid_args += ["--params", "k1=n_folds:1", "k3=n_folds:3 fold_aggregation:'parameters' n_envs:2"]
    grid_args += ["--n-timesteps", "600", "--eval-freq", "300", "--eval-episodes", "1", "--jobs", "2", "--oversubscribe"]
    run_script("run.py", *grid_args)  # (--oversubscribe: two jobs also on a 1-CPU machine)

    grid = benchmark_module("grid")
    for label, n_folds, aggregation, n_envs in (("k1", 1, "gradient", 8), ("k3", 3, "parameters", 2)):
        folder = logs / "kf" / f"{label}_CartPole-v1_s0"
        done = json.loads((folder / "done.json").read_text())
        assert done["status"] == "done", done
        assert "--algo ppo_kfold" in done["command"] and "--hyperparams" in done["command"]
        config = grid.read_zoo_yaml(grid.experiment_dir(folder, label), "config.yml")
        assert (config["n_folds"], config["fold_aggregation"], config["n_envs"]) == (n_folds, aggregation, n_envs)

    # overrides for a label that is not run, or that the zoo would drop, are refused
    run = benchmark_module("run")
    for bad in (["--params", "k9=n_folds:2"], ["--", "-params", "n_envs:4"]):
        with pytest.raises(SystemExit):
            run.parse_args([*grid_args, *bad])

    # a later invocation with other overrides warns instead of silently reusing the runs
    other = [a if a != "k1=n_folds:1" else "k1=n_folds:2" for a in grid_args]
    planned = run_script("run.py", *other, "--dry-run")  # as a shell script: the warning is a comment too
    assert all(line.startswith("# ") for line in planned.stdout.splitlines()), planned.stdout
    assert "# warning: k1 CartPole-v1 s0 is done with other settings (params" in planned.stdout, planned.stdout
    changed = run_script("run.py", *other)
    assert "k1 CartPole-v1 s0 is done with other settings (params" in changed.stdout, changed.stdout


def test_kfold_tables_fill_in_from_finished_runs(tmp_path: Path) -> None:
    """benchmarks/kfold_tables.py: per-K mean ± std of final returns, mean − std in bold, CPU-time ratios, verdict."""
    kfold_tables = benchmark_module("kfold_tables")
    logs, out = tmp_path / "logs", tmp_path / "results"

    def finished_run(
        label: str,
        env: str,
        seed: int,
        final: float,
        record: dict,
        fallbacks: tuple = (),
        kls: tuple = (),
        grid: str = "kfold",
    ) -> None:
        logged = [{"train/fold_fallback": float(f)} for f in fallbacks] + [{"train/kl_divergence_loss": kl} for kl in kls]
        write_finished_run(logs / grid, label, env, seed, (0.0, final), record, sb3_stdout(logged))

    finals = {"trpo_k1": (100.0, 300.0), "trpo_m2_k2": (190.0, 210.0), "trpo_m2_k4": (400.0, 0.0)}
    cpu = {"trpo_k1": 50.0, "trpo_m2_k2": 100.0, "trpo_m2_k4": 200.0}
    fallbacks = {"trpo_k1": (), "trpo_m2_k2": (0, 0, 0, 1), "trpo_m2_k4": (1, 1)}
    for label, returns in finals.items():
        for seed, final in enumerate(returns):
            # wall-clock times that would give other ratios: the CPU times must be the ones used
            record = {"cpu_seconds": cpu[label], "wall_seconds": 1000.0 - cpu[label]}
            kls = (0.004, 0.006) if label == "trpo_k1" else (0.5,)  # only K = 1's are reported
            finished_run(label, "Hopper-v5", seed, final, record, fallbacks[label], kls)
    finished_run("trpo_k1", "Walker2d-v5", 0, 50.0, {"wall_seconds": 10.0})  # one seed: no spread yet
    finished_run("trpo_m2_k2", "Walker2d-v5", 0, 20.0, {"wall_seconds": 30.0})
    # KFoldPPO's table reads its own grid; the first PPO grid's runs (grid kfold) have a table of their own
    finished_run("ppo_k1", "Hopper-v5", 0, 11.0, {"wall_seconds": 10.0}, grid="kfold_ppo")
    # the critic-matched PPO table has only K > 1 runs of its own: its K = 1 column is kfold_ppo's
    finished_run("ppo_m2_k4", "Hopper-v5", 0, 44.0, {"wall_seconds": 40.0}, grid="kfold_ppo_critic")
    finished_run("ppo_k1", "Hopper-v5", 1, 55.0, {"wall_seconds": 10.0}, grid="kfold_ppo_critic")  # not shown
    finished_run("ppo_k1", "Hopper-v5", 0, 22.0, {"wall_seconds": 10.0})
    finished_run("ppo_m2_k2", "Hopper-v5", 0, 33.0, {"wall_seconds": 20.0})
    finished_run("trpo_m2_k8", "Hopper-v5", 0, 1.0, {"wall_seconds": 10.0})  # a K outside the tables: not counted

    collect_records(logs, tmp_path / "records")
    assert kfold_tables.main(["--records", str(tmp_path / "records"), "--out", str(out)]) == 0
    markdown = (out / "kfold.md").read_text()
    # 4 tables + the first PPO grid's + TNPG with rllab's rule, 27 runs each, + the critic-matched PPO table's 18, less
    # the K = 1 runs that two tables show (TRPO's 9, PPO's 9): 171
    assert "- 12 of the tables' 171 runs complete" in markdown
    ppo_tables = markdown.split("## Method 2 with KFoldPPO")[1:]
    assert "our settings" in ppo_tables[0] and "| Hopper | 11.0 ± 0.0 (n=1) | — | — |" in ppo_tables[0]
    assert "like the value head" in ppo_tables[1]
    assert "| Hopper | 11.0 ± 0.0 (n=1) | — | 44.0 ± 0.0 (n=1) | — | 4.00x |" in ppo_tables[1]
    assert "8 envs x 512" in ppo_tables[2] and "| Hopper | 22.0 ± 0.0 (n=1) | 33.0 ± 0.0 (n=1) | — | 2.00x |" in ppo_tables[2]
    for key in ("ppo_m2", "ppo_m2_critic", "ppo_m2_8x512"):
        assert (out / f"kfold_{key}_Hopper-v5.png").is_file()
    section = markdown.split("## Method 2 (gradient averaging) with TRPO")[1].split("\n## ")[0]
    rows = {
        line.split("|")[1].strip(): [c.strip() for c in line.strip("|").split("|")]
        for line in section.splitlines()
        if line.startswith("| ")
    }
    # Hopper, K=1: 200 ± 100 (lower bound 100); K=2: 200 ± 10 (190, the best); K=4: 200 ± 200 (0)
    assert rows["Hopper"][1:4] == ["200.0 ± 100.0 (n=2)", "**200.0 ± 10.0 (n=2)**", "200.0 ± 200.0 (n=2)"]
    assert rows["Hopper"][4:6] == ["2.00x", "4.00x"]  # CPU seconds, not wall-clock
    assert rows["Hopper"][6:] == ["727.7 ± 242.6", "**786.0 ± 171.1**", "847.7 ± 274.0"]  # the paper's: 614.9 > 573.7
    # Walker: single seeds are shown, not bolded, not judged; the wall-clock fallback gives the ratio
    assert rows["Walker"][1:5] == ["50.0 ± 0.0 (n=1)", "20.0 ± 0.0 (n=1)", "—", "3.00x"]
    assert rows["Cheetah"][1:4] == ["—", "—", "—"]  # no runs yet: empty cells, not zeros
    assert "Provisional (fewer than 3 seeds in some cells): mean − std higher with K > 1 than with K = 1 on 1 of 1" in section
    assert "Hopper: K = 2 above K = 1 (190 vs 100; n = 2/2)" in section
    # the last 3 evaluations of (0, final) average to final / 2: K = 1 (50, 150), K = 2 (95, 105), K = 4 (200, 0)
    assert "last 3 evaluations: Provisional" in section and "Hopper: K = 2 above K = 1 (95 vs 50; n = 2/2)" in section
    assert "K = 2: 25%, K = 4: 100%" in section  # fallback share of the logged updates
    assert (out / "kfold_trpo_m2_Hopper-v5.png").read_bytes().startswith(b"\x89PNG")
    # sb3-contrib's per-dimension KL times Hopper's 3 action dimensions: mean(0.004, 0.006) x 3
    assert "mean joint KL per step: 0.015 on Hopper." in markdown

    assert "Kota, Mishra, Srinivasa et al." in markdown  # the paper's numbers come with their source (the study file)
    headline = (out / "snippets" / "kfold.md").read_text()
    assert "TRPO Method 2 1 of 1 (provisional: fewer than 3 seeds in some cells)" in headline  # Hopper only
    assert "TRPO Method 1 —" in headline  # nothing to judge yet


@pytest.mark.parametrize(
    ("algo", "conf", "batch"), [("trpo_kfold", "trpo_paper.yml", 50_000), ("npg_kfold", "npg_paper.yml", 5_000)]
)
def test_kfold_paper_configurations_keep_the_papers_settings(algo: str, conf: str, batch: int, tmp_path: Path) -> None:
    """The K-fold study's configurations, built through rl-zoo3 as its runs are, collect the paper's
    data size per iteration and use its networks (policy 100-50 tanh, fold critics 32-32), for K = 4."""
    import rl_zoo3
    from torch import nn

    for env_id in ("Walker2d-v5", "Hopper-v5", "HalfCheetah-v5"):
        with zoo_model(algo, env_id, BENCHMARKS / "conf" / "kfold" / conf, tmp_path, n_folds=4) as model:
            assert type(model) is rl_zoo3.ALGOS[algo]
            assert model.n_steps * model.get_env().num_envs == batch
            pi_layers = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
            assert [m.out_features for m in pi_layers] == [100, 50]
            assert isinstance(model.policy.mlp_extractor.policy_net[1], nn.Tanh)
            assert model.n_folds == 4 and len(model.fold_critics) == 4
            for critic in model.fold_critics:
                hidden = [m.out_features for m in critic.modules() if isinstance(m, nn.Linear)][:-1]
                assert hidden == [32, 32]


def test_kfold_pick_ranks_variants_by_mean_minus_std(tmp_path: Path) -> None:
    """benchmarks/kfold_pick.py: the K > 1 variant with the best mean − std of the last-3-evaluation means; K and the
    method come from the configuration each run trained with, not from its label."""
    logs = tmp_path / "logs"
    # last 3 evaluations' means per seed: K = 1 (90, 110) -> 100 ± 10; M1 K = 2 (150, 50) -> 100 ± 50; M2 K = 2 and
    # M1 K = 4 (80, 100) -> 90 ± 10, a tie that the smaller K wins (M1 K = 4 comes first on disk); M2 K = 4 one seed
    # (not picked). Labels that say nothing about K: the configuration does.
    seeds = {"base": (90, 110), "avg2": (150, 50), "avg4": (80, 100), "grad2": (80, 100), "grad4": (200,)}
    folds = {"base": (1, "gradient"), "avg2": (2, "parameters"), "avg4": (4, "parameters"), "grad2": (2, "gradient")}
    folds["grad4"] = (4, "gradient")
    for label, means in seeds.items():
        k, method = folds[label]
        for seed, mean in enumerate(means):
            # as the runner records them: the hyperparameter file the zoo read, CPU seconds (K = 1 100 s, grad2
            # 150 s), the command (its zoo algorithm) and for K > 1 the logged train/fold_fallback (grad2: 1 of 4)
            record = {"hyperparams_file": str(BENCHMARKS.parent / "hyperparams" / "ppo_kfold.yml")}
            record["cpu_seconds"] = 150.0 if label == "grad2" else 100.0
            record["params"] = [f"n_folds:{k}", f"fold_aggregation:'{method}'", "n_envs:8"]
            record["argv"] = ["python", "-m", "sb3_pgx", "train", "--algo", "ppo_kfold"]
            fallbacks = [float(seed == 0), 0.0] if label == "grad2" else [0.0]
            log = sb3_stdout([{"train/fold_fallback": value} for value in fallbacks]) if k > 1 else ""
            config = {"n_folds": k, "fold_aggregation": method, "n_envs": 8}
            returns = (-1000.0, mean - 1, mean, mean + 1)
            write_finished_run(logs / "kfold_check", label, "CartPole-v1", seed, returns, record, log, config)
    collect_records(logs, tmp_path / "records")
    kfold_pick = benchmark_module("kfold_pick")
    assert kfold_pick.main(["--records", str(tmp_path / "records"), "--out", str(tmp_path)]) == 0
    markdown = (tmp_path / "kfold_tuning.md").read_text()
    rows = {line.split("|")[1].strip(): line for line in markdown.splitlines() if line.startswith("| ") and "|---" not in line}
    assert "| grad2 | 2 | gradient |" in rows["grad2"] and "| avg4 | 4 | parameters |" in rows["avg4"]
    assert "**picked**" in rows["grad2"] and "| 80.0 |" in rows["grad2"]  # 90 - 10 beats 100 - 50
    assert sum("**picked**" in row for row in rows.values()) == 1
    assert "Picked grad2: mean − std 80.0, below K = 1's 90.0." in markdown
    assert "Hyperparameters: `hyperparams/ppo_kfold.yml`." in markdown  # a path of this checkout, portable
    assert "Overrides of the entry: `n_envs:8`." in markdown
    assert "| 1.50x | 25% |" in rows["grad2"] and "| 1.00x | 0% |" in rows["avg2"]
    assert "| 1.00x | — |" in rows["base"]  # K = 1 has no folds to fall back from
    # the overrides line names what the study changed in the entry, wherever the K-fold keywords stand
    record = {"params": ["n_envs:8", "n_folds:2", "batch_size:64", "fold_aggregation:'gradient'"]}
    assert kfold_pick.overrides(record) == "n_envs:8 batch_size:64"
    assert kfold_pick.overrides({"params": ["n_folds:1", "fold_aggregation:'gradient'"]}) == ""


def test_kfold_pick_names_entry_changes_since_the_runs(tmp_path: Path) -> None:
    """A table whose runs trained with settings the entry no longer has says which keys changed (not the ones that
    the run set on its command line)."""
    kfold_pick = benchmark_module("kfold_pick")
    entry = yaml.safe_load((BENCHMARKS.parent / "hyperparams" / "ppo_kfold.yml").read_text())["CartPole-v1"]
    trained = {**entry, "n_folds": 1, "n_baseline_epochs": entry["n_baseline_epochs"] + 1, "n_envs": 3}
    trained.pop("baseline_net_arch")
    record = {"hyperparams_file": "hyperparams/ppo_kfold.yml", "params": ["n_folds:1"], "config": trained}
    record.update(algo="ppo_k1", env="CartPole-v1", seed=0, zoo_algo="ppo_kfold")
    record["evaluations"] = {"timesteps": [1000], "returns": [[1.0]], "lengths": [[1]]}
    run = kfold_pick.RunResult.from_record(record)
    summaries = kfold_pick.summarize([run], reference="")["CartPole-v1"]
    assert kfold_pick.entry_changes("CartPole-v1", summaries) == [
        f"`baseline_net_arch`: unset -> {entry['baseline_net_arch']}",
        f"`n_baseline_epochs`: {entry['n_baseline_epochs'] + 1} -> {entry['n_baseline_epochs']}",
        f"`n_envs`: 3 -> {entry['n_envs']}",
    ]
    run.record["config"] = {**entry, "n_folds": 1}
    assert kfold_pick.entry_changes("CartPole-v1", summaries) == []  # n_folds is the run's own override


def test_reports_name_paths_relative_to_the_repository() -> None:
    """Reports show paths inside the checkout relative to its root, not this machine's absolute paths."""
    grid = benchmark_module("grid")
    assert grid.relative_to_repo(grid.REPO / "hyperparams" / "ppo_kfold.yml") == "hyperparams/ppo_kfold.yml"
    assert grid.relative_to_repo(str(grid.REPO / "benchmarks" / "logs")) == "benchmarks/logs"
    assert grid.relative_to_repo(grid.REPO) == "."
    assert grid.relative_to_repo("/opt/elsewhere/ppo.yml") == "/opt/elsewhere/ppo.yml"
    command = f"python -m sb3_pgx train -f {grid.REPO}/benchmarks/logs/g/run --conf-file {grid.REPO}/hyperparams/a.yml"
    relative = "python -m sb3_pgx train -f benchmarks/logs/g/run --conf-file hyperparams/a.yml"
    assert grid.repo_relative_command(command) == relative
    assert grid.repo_relative_command("python /opt/elsewhere/run.py") == "python /opt/elsewhere/run.py"
    assert grid.repo_relative_command(f"/opt/venv/bin/python3 {grid.REPO}/benchmarks/run.py") == "python benchmarks/run.py"


def test_parameter_fingerprint_compare_finds_a_changed_tensor(tmp_path: Path) -> None:
    import numpy as np

    before, after, same = tmp_path / "before.npz", tmp_path / "after.npz", tmp_path / "same.npz"
    arrays = {"ppg|CartPole-v1|policy|w": np.arange(4.0), "vpg|CartPole-v1|policy|w": np.ones(3)}
    np.savez(before, **arrays)
    np.savez(same, **arrays)
    np.savez(after, **{**arrays, "vpg|CartPole-v1|policy|w": np.array([1.0, 1.0, 1.0 + 1e-7])})
    identical = run_script("parameter_fingerprint.py", "compare", str(before), str(same))
    assert "2 of 2 cases bit-identical" in identical.stdout
    changed = subprocess.run(
        [sys.executable, str(BENCHMARKS / "parameter_fingerprint.py"), "compare", str(before), str(after)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
    )
    assert changed.returncode == 1
    assert "vpg|CartPole-v1" in changed.stdout and "DIFFERENT" in changed.stdout and "1 of 2" in changed.stdout


def test_import_time_reports_both_packages_and_their_ratio(tmp_path: Path) -> None:
    out = tmp_path / "import_time.md"
    result = run_script("import_time.py", "--repeats", "1", "--out", str(out))
    assert result.returncode == 0, result.stderr
    text = out.read_text()
    assert "| `sb3_contrib` |" in text and "| `sb3_pgx` |" in text
    assert "Ratio sb3_pgx / sb3_contrib: wall " in text


def test_threads_table_reports_medians_and_their_ratio() -> None:
    threads = benchmark_module("threads")
    case = ("ppg", "LunarLander-v3", 1000)
    samples = {
        case: {
            "default": [{"wall": 30.0, "cpu": 50.0}, {"wall": 50.0, "cpu": 70.0}, {"wall": 40.0, "cpu": 60.0}],
            "1 thread": [{"wall": 20.0, "cpu": 19.0}, {"wall": 10.0, "cpu": 9.0}, {"wall": 30.0, "cpu": 29.0}],
        }
    }
    lines = threads.table(samples)
    assert lines[2] == "| `ppg` | LunarLander-v3 | 1000 | 40.0 | 20.0 | 2.00x | 60.0 | 19.0 |"
    assert lines[-1].endswith("**2.00x**.")


def test_first_hour_keeps_the_last_lines_a_user_sees() -> None:
    first_hour = benchmark_module("first_hour")
    output = "Loading\n\n 10%|#  \r 50%|#####  \r100%|##########|  \nSaving to logs/ppg   \n"
    assert first_hour.closing_lines(output, 3) == ["Loading", "100%|##########|", "Saving to logs/ppg"]


def test_run_records_are_compact_portable_and_read_sb3_csv(tmp_path: Path) -> None:
    """benchmarks/records.py: a finished run folder -> one JSON record without machine paths; train/* scalars from
    SB3's progress.csv, none (and said so) for a run without one."""
    records = benchmark_module("records")
    logs = tmp_path / "logs" / "g"
    checkout = tmp_path / "checkout"
    argv = ["/opt/venv/bin/python", "-m", "sb3_pgx", "train", "--algo", "npg_kfold", "--env", "Hopper-v5"]
    argv += ["-f", str(logs / "k1_Hopper-v5_s0"), "--conf-file", str(checkout / "benchmarks/conf/kfold/npg_paper.yml")]
    done = {"status": "done", "argv": argv, "cpu_seconds": 12.3456789, "software": {"torch": "2.13.0", "commit": "abc"}}
    write_finished_run(logs, "k1", "Hopper-v5", 0, (10.0, 20.123456789), {**done, "run_id": "k1_Hopper-v5_s0"})
    write_finished_run(logs, "k2", "Hopper-v5", 0, (5.0,), {**done, "run_id": "k2_Hopper-v5_s0"})
    exp_dir = logs / "k1_Hopper-v5_s0" / "algo" / "Hopper-v5_1"
    (exp_dir / "progress.csv").write_text(
        "rollout/ep_rew_mean,time/total_timesteps,train/step_rejected\n1.5,5000,1.0\n2.5,10000,\n"
    )

    written = records.collect("g", tmp_path / "logs", tmp_path / "records")
    assert [path.name for path in written] == ["k1_Hopper-v5_s0.json", "k2_Hopper-v5_s0.json"]
    record = json.loads(written[0].read_text())
    assert record["schema"] == records.SCHEMA and record["study"] == "g" and record["commit"] == "abc"
    assert record["zoo_algo"] == "npg_kfold" and "commit" not in record["software"]
    assert record["command"][:2] == ["python", "-m"]
    assert record["command"][-3:] == ["RUN", "--conf-file", "benchmarks/conf/kfold/npg_paper.yml"]
    assert str(tmp_path) not in written[0].read_text() and "/opt/venv" not in written[0].read_text()
    assert record["cpu_seconds"] == 12.345679  # eight significant digits
    assert record["evaluations"]["timesteps"] == [50000, 100000]
    assert record["evaluations"]["returns"] == [[10.0, 10.0], [20.123457, 20.123457]]
    assert record["train"] == {"time/total_timesteps": [5000.0, 10000.0], "train/step_rejected": [1.0, None]}
    assert record["train_source"] == "progress.csv"
    assert json.loads(written[1].read_text())["train_source"].startswith("none")

    (logs / "k3_Hopper-v5_s0").mkdir()  # a run without done.json is not a finished run
    with pytest.raises(ValueError, match="not a finished run"):
        records.build_record(logs / "k3_Hopper-v5_s0", "g")


STUDY_NAMES = sorted(path.stem for path in (BENCHMARKS / "studies").glob("*.yml"))


@pytest.mark.parametrize("name", STUDY_NAMES)
def test_committed_records_are_runs_of_their_study(name: str) -> None:
    """Every committed run record of a study is one of the study file's runs, with its zoo algorithm, overrides,
    budget, evaluation and hyperparameter file (or the configuration that file gives)."""
    records, study = benchmark_module("records"), benchmark_module("study")
    spec = study.load_study(name)
    runs, _ = records.load(records.RECORDS, name)
    assert [problem for record in runs for problem in spec.record_problems(record)] == []
    assert len(set(spec.run_specs())) == spec.n_runs


def test_a_record_that_is_not_the_studys_run_is_named() -> None:
    records, study = benchmark_module("records"), benchmark_module("study")
    kfold = study.load_study("kfold")
    record = next(r for r in records.load(records.RECORDS, "kfold")[0] if r["algo"] == "npg_m2_k2")
    assert kfold.record_problems(record) == []  # trained from the file's earlier name, with the same configuration
    where = f"record {record['run_id']}"
    assert kfold.record_problems({**record, "n_timesteps": 5}) == [f"{where}: budget 5, the study's 1000000"]
    assert kfold.record_problems({**record, "seed": 7}) == [f"record {record['run_id']}: not one of the study's runs"]
    # another configuration: then the file and the overrides must be the study's, and here neither is
    other = {**record, "config": {**record["config"], "n_folds": 4}, "params": ["n_folds:4"]}
    assert kfold.record_problems(other) == [
        f"{where}: overrides ['n_folds:4'], the study's ['n_folds:2', \"fold_aggregation:'gradient'\"]",
        f"{where}: hyperparameter file 'benchmarks/conf/kfold/npg_seed.yml', "
        "the study's 'benchmarks/conf/kfold/npg_paper.yml'",
    ]
    # a variant without a file: its configuration must be the entry of the file `train` picks today
    ppg = study.load_study("ppg_lunarlander")
    recorded = next(r for r in records.load(records.RECORDS, "ppg_lunarlander")[0] if r["algo"] == "ppg")
    assert ppg.record_problems(recorded) == []
    stale = {**recorded, "config": {**recorded["config"], "n_epochs": 99}}
    assert ppg.record_problems(stale) == [
        f"record {recorded['run_id']}: configuration 'other n_epochs', the study's \"the entry of today's file\""
    ]
    # a setting that moved from the file into the study's overrides: the configuration decides
    ppo = next(r for r in records.load(records.RECORDS, "kfold")[0] if r["algo"] == "ppo_m2_k2")
    assert "n_steps:512" not in ppo["params"] and ppo["config"]["n_steps"] == 512 and kfold.record_problems(ppo) == []


def test_study_files_are_checked_with_errors_naming_the_key(tmp_path: Path) -> None:
    study = benchmark_module("study")
    good = {
        "title": "t",
        "variants": {"ppg": {"algo": "ppg"}},
        "envs": ["CartPole-v1"],
        "seeds": [0],
        "evaluation": {"freq": 1000, "episodes": 2},
    }
    bad = [
        ({"colour": "red"}, "unknown key(s) ['colour']"),
        ({"reference": "ppo"}, "'reference' 'ppo' is not a variant"),
        ({"variants": {"ppg": {"algo": "ppg", "hyperparams": "no/such.yml"}}}, "no file no/such.yml"),
        ({"variants": {"x": {"algorithm": "ppg"}}}, "unknown key(s) ['algorithm']"),
        ({"seeds": ["0"]}, "'seeds' is a list of distinct integers"),
        ({"budget": {"Hopper-v5": 10}}, "'budget' is a positive integer, or a mapping from some of the study's envs"),
        ({"budget": True}, "'budget' is a positive integer"),
        ({"budget": {"CartPole-v1": "lots"}}, "'budget' is a positive integer"),
        ({"evaluation": {"freq": "10k", "episodes": 2}}, "'evaluation' needs integers freq and episodes"),
        ({"thresholds": {"Hopper-v5": 100}}, "'thresholds' maps some of the study's envs to numbers"),
        ({"seeds": [0, 0]}, "'seeds' is a list of distinct integers"),
        ({"variants": {"a b": {"algo": "ppg"}}}, "variant label ['a b']: letters, digits"),
        ({"variants": {"x": {"algo": "ppg", "overrides": {"policy_kwargs": "dict(a=[64, 64])"}}}}, "has a space"),
        ({"report": {"script": "kfold_tables.py", "args": "--name"}}, "'report' is 'comparison', {script"),
        ({"report": {"script": "no_such_script.py"}}, "'report' is 'comparison', {script"),
        ({"report": {"in": "elsewhere"}}, "'report': no study 'elsewhere' to be reported in"),
        ({"references": {"paper": {"Hopper": [1, 2]}}}, "reference 'paper' needs a 'source'"),
        (
            {"variants": {"x": {"algo": "ppg", "env_overrides": {"Hopper-v5": {"n_epochs": 3}}}}},
            "variant 'x': 'env_overrides' maps some of the study's envs",
        ),
        ({"variants": {"x": {"algo": "ppg", "envs": ["Hopper-v5"]}}}, "variant 'x': 'envs' is a list of some"),
        ({"references": {"zoo": {"source": "z", "scores": {"CartPole-v1": {"ppg": [1, 2]}}}}}, "'scores' maps envs"),
        ({"random_scores": {"Hopper-v5": 1.0}}, "'random_scores' maps some of the study's envs"),
        ({"headline": ["nope"]}, "'headline' is a list of variants"),
        ({"after_run": {"script": "no_such_script.py"}}, "'after_run' is {script: <a script in benchmarks/>"),
        ({"after_run": {"script": "path_following.py", "args": ["a b"]}}, "'after_run' is {script"),
        ({"after_run": "path_following.py"}, "'after_run' is {script"),
    ]
    for change, message in bad:
        (tmp_path / "s.yml").write_text(yaml.safe_dump({**good, **change}))
        with pytest.raises(study.StudyError, match=re.escape(message)):
            study.load_study("s", tmp_path)
    (tmp_path / "s.yml").write_text(yaml.safe_dump(good))
    loaded = study.load_study("s", tmp_path)
    assert loaded.runner_invocations()[0][:6] == ["--name", "s", "--algos", "ppg", "--envs", "CartPole-v1"]
    assert loaded.report_args() == [("report.py", ["--name", "s", "--reference", "ppg"])]  # default: the first variant
    (tmp_path / "s.yml").write_text(yaml.safe_dump({**good, "after_run": {"script": "path_following.py", "args": ["x"]}}))
    [args] = study.load_study("s", tmp_path).runner_invocations()
    assert args[args.index("--after-run") + 1] == "path_following.py x"
    # a variant under its own label without a file: the runner lets `train` pick the file, as for a plain algo
    (tmp_path / "s.yml").write_text(
        yaml.safe_dump({**good, "variants": {"long": {"algo": "ppo", "overrides": {"n_epochs": 20}}}})
    )
    [args] = study.load_study("s", tmp_path).runner_invocations()
    assert args[args.index("--variant") + 1] == "long=ppo" and args[args.index("--params") + 1] == "long=n_epochs:20"
    run = benchmark_module("run")
    parsed, _ = run.parse_args(args)
    assert parsed.variant == {"long": ("ppo", None)}
    assert "--conf-file" not in run.train_command(run.RunSpec("long", "CartPole-v1", 0), Path("RUN"), parsed, [])
    # per-env overrides come after the variant's own, for that env only; a variant on some envs runs on those only
    two_envs = {**good, "envs": ["CartPole-v1", "Acrobot-v1"]}
    variants = {
        "k2": {"algo": "ppo", "overrides": {"n_epochs": 2}, "env_overrides": {"Acrobot-v1": {"n_steps": 64}}},
        "short": {"algo": "ppo", "envs": ["Acrobot-v1"]},
    }
    (tmp_path / "s.yml").write_text(yaml.safe_dump({**two_envs, "variants": variants}))
    loaded = study.load_study("s", tmp_path)
    assert [spec.run_id for spec in loaded.run_specs()] == ["k2_CartPole-v1_s0", "k2_Acrobot-v1_s0", "short_Acrobot-v1_s0"]
    first, second = loaded.runner_invocations()
    assert second[second.index("--algos") : second.index("--seeds")] == ["--algos", "short", "--envs", "Acrobot-v1"]
    # a part of the study: some variants, some seeds
    (tmp_path / "s.yml").write_text(yaml.safe_dump({**two_envs, "variants": variants, "seeds": [0, 1, 2]}))
    [part] = study.load_study("s", tmp_path).runner_invocations(variants=["short"], seeds=[2, 1])
    chosen = part[part.index("--algos") : part.index("--variant")]
    assert chosen == ["--algos", "short", "--envs", "Acrobot-v1", "--seeds", "1", "2"]
    # some envs: a variant that runs on none of them is left out
    [part] = study.load_study("s", tmp_path).runner_invocations(envs=["CartPole-v1"])
    assert part[part.index("--algos") : part.index("--seeds")] == ["--algos", "k2", "--envs", "CartPole-v1"]
    for part_of in ({"variants": ["nope"]}, {"seeds": [7]}, {"envs": ["Nope-v0"]}):
        with pytest.raises(
            study.StudyError, match=r"study 's': no (variants \['nope'\]|seeds \[7\]|envs \['Nope-v0'\]) \(known"
        ):
            loaded.runner_invocations(**part_of)
    parsed, _ = run.parse_args(first)
    commands = {env: run.train_command(run.RunSpec("k2", env, 0), Path("RUN"), parsed, []) for env in two_envs["envs"]}
    assert commands["CartPole-v1"][-2:] == ["--hyperparams", "n_epochs:2"]
    assert commands["Acrobot-v1"][-3:] == ["--hyperparams", "n_epochs:2", "n_steps:64"]
    with pytest.raises(study.StudyError, match=r"no study 'nope' \(known: s\)"):
        study.load_study("nope", tmp_path)


def test_a_variant_can_take_its_runs_from_another_study(tmp_path: Path, monkeypatch) -> None:
    """``runs_from``: a variant of another study, with that study's settings, whose runs are trained there once and
    read by both reports; refused where those runs would not be runs of this study."""
    study, report = benchmark_module("study"), benchmark_module("report")
    studies, logs, records_dir = tmp_path / "studies", tmp_path / "logs", tmp_path / "records"
    studies.mkdir()
    common = {"budget": 1000, "evaluation": {"freq": 500, "episodes": 2}, "seeds": [0, 1]}
    main = {"title": "m", "variants": {"ppg": {"algo": "ppg", "overrides": {"n_epochs": 2}}, "ppo": {"algo": "ppo"}}}
    main |= {**common, "envs": ["E1", "E2"], "seeds": [0, 1, 2]}
    ablation = {"title": "a", "variants": {"ppg": {"runs_from": "main"}, "x": {"algo": "ppg"}}, "envs": ["E1"]}
    ablation |= {**common, "reference": "ppg"}
    (studies / "main.yml").write_text(yaml.safe_dump(main))
    (studies / "a.yml").write_text(yaml.safe_dump(ablation))
    loaded = study.load_study("a", studies)
    assert loaded.variant("ppg") == study.Variant("ppg", "ppg", None, {"n_epochs": "2"}, {}, ("E1",), "main")
    assert loaded.runs_from == {"ppg": "main"} and len(loaded.run_specs()) == 4
    [args] = loaded.runner_invocations()  # the borrowed runs are not trained here
    assert args[args.index("--algos") : args.index("--envs")] == ["--algos", "x"]
    with pytest.raises(study.StudyError, match="the runs of 'ppg' are those of study 'main': run them there"):
        loaded.runner_invocations(variants=["ppg", "x"])
    borrowing = {**main, "variants": {**main["variants"], "y": {"runs_from": "a"}}}
    bad = [
        ({"variants": {"ppg": {"runs_from": "nope"}}}, "variant 'ppg': 'runs_from' 'nope' is not another study"),
        ({"variants": {"ppg": {"runs_from": "a"}}}, "'runs_from' 'a' is not another study"),
        ({"variants": {**ablation["variants"], "k2": {"runs_from": "main"}}}, "'runs_from' 'main' has no variant 'k2'"),
        ({"variants": {"ppg": {"runs_from": "main", "algo": "ppg"}}}, "with 'runs_from' (a study's name) only 'envs'"),
        ({"seeds": [0, 5]}, "'runs_from' 'main' has no seeds [5]"),
        ({"budget": 2000}, "'runs_from' 'main' has another budget on E1: 1000, here 2000"),
        ({"evaluation": {"freq": 500, "episodes": 5}}, "'runs_from' 'main' has another evaluation"),
        ({"envs": ["E3"]}, "'runs_from' 'main' does not run it on ['E3'] (give the variant 'envs' of ['E1', 'E2'])"),
        ({"report": {"in": "main"}}, "only a study with the comparison report can borrow runs"),
        ({"after_run": {"script": "path_following.py"}}, "'runs_from' 'main' has another after_run: []"),
    ]
    # a budget per env here, equal to the other study's single budget: the same runs
    (studies / "a.yml").write_text(yaml.safe_dump({**ablation, "budget": {"E1": 1000}}))
    assert study.load_study("a", studies).variant("ppg").algo == "ppg"
    (studies / "a.yml").write_text(yaml.safe_dump(ablation))
    for change, message in bad:
        (studies / "a.yml").write_text(yaml.safe_dump({**ablation, **change}))
        with pytest.raises(study.StudyError, match=re.escape(message)):
            study.load_study("a", studies)
    (studies / "a.yml").write_text(yaml.safe_dump(ablation))
    (studies / "main.yml").write_text(yaml.safe_dump(borrowing))
    (studies / "b.yml").write_text(yaml.safe_dump({**ablation, "variants": {"y": {"runs_from": "main"}}, "reference": "y"}))
    with pytest.raises(study.StudyError, match="'runs_from' 'main': there, too, its runs are another study's"):
        study.load_study("b", studies)
    (studies / "main.yml").write_text(yaml.safe_dump(main))
    (studies / "b.yml").unlink()
    tunings = tmp_path / "tunings"
    tunings.mkdir()
    tuning = {"title": "t", "variants": {"ppg": {"runs_from": "main"}}, "envs": ["E1"], "trials": 2, "budget": 100}
    (tunings / "t.yml").write_text(yaml.safe_dump({**tuning, "evaluations": 1, "eval_episodes": 1}))
    with pytest.raises(study.StudyError, match="variant 'ppg': 'runs_from' is for study files only"):
        benchmark_module("tune").load_tuning("t", tunings)

    # the report reads the borrowed runs from the other study's records, only those of its own envs and seeds
    for env, seed in (("E1", 0), ("E1", 1), ("E1", 2), ("E2", 0)):
        write_finished_run(logs / "main", "ppg", env, seed, (0.0, 1.0 + seed), {"n_timesteps": 1000})
    write_finished_run(logs / "a", "x", "E1", 0, (0.0, 5.0), {"n_timesteps": 1000})
    collect_records(logs, records_dir)
    runs, _ = report.load_runs(records_dir, "a", loaded.run_specs(), loaded.runs_from)
    complete = sorted(run.spec.run_id for run in runs if run.complete)
    assert complete == ["ppg_E1_s0", "ppg_E1_s1", "x_E1_s0"]
    assert [run.spec.run_id for run in runs if not run.complete] == ["x_E1_s1"]
    table = report.summarize(runs, "ppg")
    thresholds = {env: (None, "") for env in table}
    markdown = report.render_markdown(
        "a", records_dir / "a", [], runs, table, thresholds, {}, "ppg", None, None, loaded.runs_from
    )
    assert "The runs of `ppg` are study `main`'s, trained once for both (records in `" in markdown
    # the invocations that trained the borrowed runs are listed too (machine and --jobs), without adding their runs;
    # the other study's invocations that trained none of them are not
    grid_module = benchmark_module("grid")
    own = {"command": "python -m benchmarks run a", "date": "2026-01-02", "machine": "M1", "jobs": 1, "runs": []}
    other = {"command": "python -m benchmarks run main --jobs 2", "date": "2026-01-01", "machine": "M2", "jobs": 2}
    other["runs"] = [{"algo": "ppo", "env": "E1", "seed": 0}, {"algo": "ppg", "env": "E1", "seed": 1}]
    unrelated = {"command": "python -m benchmarks run main --variants ppo", "machine": "M3", "jobs": 3}
    unrelated["runs"] = [{"algo": "ppo", "env": "E2", "seed": 0}]
    grid_module.write_json(records_dir / "a" / grid_module.GRID_FILE, {"name": "a", "invocations": [own]})
    grid_module.write_json(records_dir / "main" / grid_module.GRID_FILE, {"invocations": [other, unrelated]})
    runs, invocations = report.load_runs(records_dir, "a", loaded.run_specs(), loaded.runs_from)
    assert [run.spec.algo for run in runs].count("ppo") == 0
    assert [(inv.get("study"), inv["machine"]) for inv in invocations] == [(None, "M1"), ("main", "M2")]
    commands = "\n".join(report.describe_commands(invocations, runs))
    assert "(`benchmarks/run.py`, in order, then those of the studies whose runs this one borrows;" in commands
    assert "python -m benchmarks run main --jobs 2  # 2026-01-01, " in commands and "; from study `main`" in commands
    assert "Machine: M1; M2; parallel runs (`--jobs`): 1, 2." in commands
    # a record is borrowed from the study its variant names only, whatever other borrowed studies hold
    records, ppo_e1 = benchmark_module("records"), benchmark_module("grid").RunSpec("ppo", "E1", 0)
    write_finished_run(logs / "b", "ppg", "E1", 0, (0.0, 9.0), {"n_timesteps": 1000})
    write_finished_run(logs / "b", "ppo", "E1", 0, (0.0, 7.0), {"n_timesteps": 1000})
    collect_records(logs, records_dir)
    borrowed = records.load_runs_from(records_dir, {"ppg": "main", "ppo": "b"}, [*loaded.run_specs(), ppo_e1])[0]
    assert sorted((r["run_id"], r["evaluations"]["returns"][-1][0]) for r in borrowed) == [
        ("ppg_E1_s0", 1.0),  # main's, not b's (9.0)
        ("ppg_E1_s1", 2.0),
        ("ppo_E1_s0", 7.0),
    ]
    # a record of its own under a variant that borrows its runs fails the report check
    command_line = benchmarks_command_line(monkeypatch)
    monkeypatch.setattr(command_line, "RECORDS", records_dir)
    monkeypatch.setattr(command_line, "load_study", lambda name: study.load_study(name, studies))
    monkeypatch.setattr(command_line, "study_names", lambda: study.study_names(studies))
    write_finished_run(logs / "a", "ppg", "E1", 0, (0.0, 3.0), {"n_timesteps": 1000})
    collect_records(logs, records_dir)
    problem = command_line.check_report("a")
    assert re.fullmatch(
        r"\d+ record\(s\) of study a are not its runs, first: record ppg_E1_s0: variant 'ppg' takes its runs "
        r"from study 'main'",
        problem,
    ), problem


def test_benchmarks_command_line_lists_and_dry_runs_studies() -> None:
    listed = subprocess.run(
        [sys.executable, "-m", "benchmarks", "list"], cwd=BENCHMARKS.parent, capture_output=True, text=True, timeout=TIMEOUT
    )
    assert listed.returncode == 0, listed.stderr
    assert all(name in listed.stdout for name in STUDY_NAMES)
    dry = subprocess.run(
        [sys.executable, "-m", "benchmarks", "run", "ppg_lunarlander", "--dry-run"],
        cwd=BENCHMARKS.parent,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert dry.returncode == 0, dry.stderr
    assert dry.stdout.count("sb3_pgx train --algo") == 6, dry.stdout
    unknown = subprocess.run(
        [sys.executable, "-m", "benchmarks", "run", "nope"],
        cwd=BENCHMARKS.parent,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert unknown.returncode == 2 and unknown.stderr.startswith("python -m benchmarks: error: no study 'nope'")
    tunings = sorted(path.stem for path in (BENCHMARKS / "tunings").glob("*.yml"))
    assert tunings and all(name in listed.stdout.split("tunings")[-1] for name in tunings)


def test_report_check_finds_a_committed_report_that_its_runs_do_not_rebuild(tmp_path: Path, monkeypatch) -> None:
    command_line = benchmarks_command_line(monkeypatch)
    committed = (BENCHMARKS / "results" / "npg_hopper.md").read_text()
    monkeypatch.setattr(command_line, "RESULTS", tmp_path)
    (tmp_path / "npg_hopper.md").write_text(committed)
    (tmp_path / "snippets").mkdir()
    for snippet in ("npg_hopper.md", "npg_hopper_brief.md"):
        shutil.copy(BENCHMARKS / "results" / "snippets" / snippet, tmp_path / "snippets")
    for plot in (BENCHMARKS / "results").glob("npg_hopper_*.png"):
        shutil.copy(plot, tmp_path)
    assert command_line.check_report("npg_hopper") == ""  # the committed runs rebuild the committed report
    final_row = next(line for line in committed.splitlines() if line.startswith("| npg_reject |"))
    (tmp_path / "npg_hopper.md").write_text(committed.replace(final_row, final_row.replace("| 3 |", "| 4 |", 1)))
    assert command_line.check_report("npg_hopper").startswith("npg_hopper.md differs from its rebuild in 2 line(s)")
    (tmp_path / "npg_hopper.md").unlink()
    assert command_line.check_report("npg_hopper") == "no committed report npg_hopper.md"
    monkeypatch.setattr(command_line, "RECORDS", tmp_path / "no_records")
    assert command_line.check_report("npg_hopper").startswith("cannot rebuild: no run records committed")


def test_quoted_results_are_filled_in_and_misquotes_found(tmp_path: Path, monkeypatch) -> None:
    """The README and the docs quote a study's generated headline between markers: `report` fills them in, the check
    names a quote that differs from the headline or has none."""
    command_line = benchmarks_command_line(monkeypatch)
    snippets = tmp_path / "snippets"
    snippets.mkdir()
    (snippets / "s.md").write_text("CartPole-v1: `a` 500.0 ± 0.0\n")
    page = tmp_path / "README.md"
    page.write_text("| PPG | <!-- results:s -->old<!-- /results --> |\nand <!-- results:t -->x<!-- /results -->\n")
    monkeypatch.setattr(command_line, "SNIPPETS", snippets)
    monkeypatch.setattr(command_line, "BENCHMARKS", tmp_path / "benchmarks")
    monkeypatch.setattr(command_line, "quoting_files", lambda: [page])
    assert len(command_line.misquotes()) == 2  # s differs, t has no headline
    assert command_line.quote_snippets({"s"}) == [page]
    assert page.read_text().startswith("| PPG | <!-- results:s -->CartPole-v1: `a` 500.0 ± 0.0<!-- /results --> |")
    assert command_line.misquotes() == [
        "README.md: the quote of t has no generated headline (benchmarks/results/snippets/t.md)"
    ]
    assert command_line.quote_snippets({"s"}) == []  # nothing left to change


def benchmarks_command_line(monkeypatch) -> ModuleType:
    """benchmarks/__main__.py as a module (it puts benchmarks/ on sys.path: undone after the test)."""
    import importlib.util

    monkeypatch.setattr(sys, "path", list(sys.path))
    spec = importlib.util.spec_from_file_location("benchmarks_command_line", BENCHMARKS / "__main__.py")
    assert spec is not None and spec.loader is not None
    command_line = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(command_line)
    return command_line


def test_recorded_paths_become_relative_to_whichever_checkout_recorded_them() -> None:
    grid = benchmark_module("grid")
    assert grid.portable_path(str(grid.REPO / "hyperparams" / "ppg.yml")) == "hyperparams/ppg.yml"
    assert grid.portable_path("/elsewhere/wt_a/benchmarks/conf/trpo.yml") == "benchmarks/conf/trpo.yml"
    assert grid.portable_path("/usr/bin/python3") == "/usr/bin/python3"
    assert grid.portable_path("relative/path") == "relative/path"
    command = "/opt/venv/bin/python benchmarks/run.py --conf trpo=/w/x/benchmarks/conf/trpo.yml"
    command += " --variant k=npg:/w/x/hyperparams/npg.yml"
    assert grid.repo_relative_command(command) == (
        "python benchmarks/run.py --conf trpo=benchmarks/conf/trpo.yml --variant k=npg:hyperparams/npg.yml"
    )
    quoted = "python -m sb3_pgx train --hyperparams 'fold_aggregation:'\"'\"'gradient'\"'\"''"
    assert grid.repo_relative_command(quoted) == quoted  # shlex round trip


def test_stats_give_the_papers_estimates_with_bootstrap_intervals() -> None:
    """benchmarks/stats.py against hand-computed values: the IQM trims a quarter at each end, the probability of
    improvement counts ties half and averages over tasks, the CIs resample runs within each task and are
    reproducible."""
    import numpy as np

    stats = benchmark_module("stats")
    assert stats.iqm([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0]).value == 4.5  # mean of 3, 4, 5, 6
    assert stats.iqm([1.0, 2.0, 9.0]).value == 4.0  # fewer than 4 scores: nothing trimmed
    assert stats.probability_of_improvement([1.0, 2.0], [0.0, 3.0]).value == 0.5  # wins 2 of 4 pairs
    assert stats.probability_of_improvement([1.0, 3.0], [1.0, 2.0]).value == 0.625  # 2 wins, 1 tie of 4
    # two tasks, X always worse on the first and better on the second: 0.5 in every resample (stratified)
    x, y = np.array([[1.0, 5.0], [2.0, 6.0]]), np.array([[3.0, 1.0], [4.0, 2.0]])
    assert stats.probability_of_improvement(x, y) == stats.Estimate(0.5, 0.5, 0.5)
    # per-task resampling keeps each column's values in its column: the mean of task means lies between them
    scores = np.array([[0.0, 100.0], [1.0, 101.0], [2.0, 102.0]])
    estimate = stats.mean(scores)
    assert estimate.value == 51.0 and 50.0 <= estimate.low < 51.0 < estimate.high <= 52.0
    assert stats.mean(scores) == estimate  # fixed seed: the same digits on every rebuild
    # stratified: each task's runs are drawn on their own, so the two columns of a resample differ in their rows
    samples = stats.resample(np.array([[0.0, 0.0], [1.0, 1.0]]), stats.random_state(), reps=200)
    assert (samples[:, :, 0] != samples[:, :, 1]).any() and set(np.unique(samples)) == {0.0, 1.0}
    constant = stats.mean([3.0, 3.0, 3.0])
    assert (constant.low, constant.high) == (3.0, 3.0)
    # the interval of the mean of 30 standard normal draws holds the sample mean and is about ±1.96/sqrt(30) wide
    draws = np.random.default_rng(1).standard_normal(30)
    wide = stats.mean(draws)
    assert wide.low < draws.mean() < wide.high and 0.55 < wide.high - wide.low < 0.85
    assert stats.Estimate(1.234, 0.5, 2.0).format(2) == "1.23 [0.50, 2.00]"
    with pytest.raises(ValueError, match="same tasks"):
        stats.probability_of_improvement(x, y[:, :1])
    with pytest.raises(ValueError, match="finite"):
        stats.mean([1.0, float("nan")])
    with pytest.raises(ValueError, match="non-empty"):
        stats.iqm([])


def test_reports_give_intervals_and_the_probability_of_improvement(tmp_path: Path) -> None:
    """report.py: per env, final returns with bootstrap CIs and P(final > reference's); across envs the probability
    of improvement averaged over envs, only when every env has the same number of runs."""
    logs, records_dir = tmp_path / "logs", tmp_path / "records"
    finals = {("a", "E1"): (1.0, 2.0, 3.0), ("ref", "E1"): (0.0, 0.5, 4.0), ("a", "E2"): (9.0, 9.0, 9.0)}
    finals[("ref", "E2")] = (1.0, 1.0, 1.0)
    for (label, env), values in finals.items():
        for seed, value in enumerate(values):
            write_finished_run(logs / "g", label, env, seed, (0.0, value), {"n_timesteps": 100})
    collect_records(logs, records_dir)
    report = benchmark_module("report")
    assert report.main(["--name", "g", "--reference", "ref", "--records", str(records_dir), "--out", str(tmp_path)]) == 0
    markdown = (tmp_path / "g.md").read_text()
    e1 = markdown.split("## E1")[1].split("## E2")[0]
    # E1: a beats ref in 6 of 9 pairs (1 > 0, 0.5; 2 > 0, 0.5; 3 > 0, 0.5)
    assert "| a | 3 | 2.0 [1.0, 3.0] | 2.0 [1.0, 3.0] | 0.67 [" in e1 and "| ref | 3 | 1.5 [" in e1
    # the README's brief headline: the ratios of the mean final returns (2.0 / 1.5 and 9 / 1) and P(better)
    brief = (tmp_path / "snippets" / "g_brief.md").read_text().strip()
    assert brief == "`a`'s final return vs `ref`'s at 100 steps, 3 seeds: E1 1.33x (P(better) 0.67); E2 9.00x (P(better) 1.00)"
    across = markdown.split("## Across envs")[1]
    assert "| a | 3 | 0.83 [" in across  # (6/9 + 9/9) / 2
    assert "normalised IQM" not in across  # no random scores: no normalised scores
    # with a random policy's return on each env (0 here): scores normalised to random 0 and ref's mean 1, IQM of all
    # 6: a's (2/3, 4/3, 2; 9, 9, 9) trim to (4/3, 2, 9, 9) -> 5.33; ref's (0, 1/3, 8/3; 1, 1, 1) to 0.83
    args = ["--name", "g", "--reference", "ref", "--records", str(records_dir), "--out", str(tmp_path)]
    assert report.main([*args, "--random", "E1=0", "E2=0"]) == 0
    across = (tmp_path / "g.md").read_text().split("## Across envs")[1]
    assert "| a | 3 | 0.83 [0." in across and " | 5.33 [" in across.split("| a |")[1].splitlines()[0]
    assert "| ref | 3 | (ref) | 0.83 [" in across
    assert "over the 2 envs; with 95% stratified" in markdown  # the sentence reads whole
    published = {"zoo": {"source": "a benchmark table", "scores": {"E1": {"ref": [3.5, 0.5, 1000000]}}}}
    assert report.published_scores(published, "E1")[2] == "- `ref`: 3.5 ± 0.5 at 1M steps (a benchmark table)."
    assert report.published_scores(published, "E2") == []
    (records_dir / "g" / "a_E2_s2.json").unlink()  # E2 has 2 runs of a now: no average over envs
    assert report.main(["--name", "g", "--reference", "ref", "--records", str(records_dir), "--out", str(tmp_path)]) == 0
    assert "| a | — | — (needs the same number of complete runs on every env) |" in (tmp_path / "g.md").read_text()
    brief = (tmp_path / "snippets" / "g_brief.md").read_text().strip()  # the seeds per pair when they differ
    pairs = "E1 1.33x (P(better) 0.67, 3 vs 3 seeds); E2 9.00x (P(better) 1.00, 2 vs 3 seeds)"
    assert brief == f"`a`'s final return vs `ref`'s at 100 steps: {pairs}"


def test_steps_to_the_references_final_return(tmp_path: Path) -> None:
    """With ``thresholds: reference`` a study's report counts the steps each variant needs to reach the reference's
    final return (mean over its seeds)."""
    logs, records_dir = tmp_path / "logs", tmp_path / "records"
    for seed in range(3):
        write_finished_run(logs / "g", "ref", "E1", seed, (0.0, 1.0, 1.5 + seed / 2), {"n_timesteps": 150_000})
        write_finished_run(logs / "g", "a", "E1", seed, (0.0, 2.5, 3.0), {"n_timesteps": 150_000})
    collect_records(logs, records_dir)
    report, study = benchmark_module("report"), benchmark_module("study")
    args = ["--name", "g", "--reference", "ref", "--records", str(records_dir), "--out", str(tmp_path)]
    assert report.main([*args, "--threshold-from-reference"]) == 0
    markdown = (tmp_path / "g.md").read_text()
    assert "Threshold: 2 (the final return of `ref`, mean over its seeds)." in markdown
    # a reaches 2 at 100k steps (every seed), ref at 150k (its seeds 1 and 2; seed 0 ends at 1.5)
    row = next(line for line in markdown.splitlines() if line.startswith("| a |")).split(" | ")
    assert row[4] == "100k (3/3)" and row[8] == "0.67x", row

    (tmp_path / "studies").mkdir()
    spec = {"title": "t", "variants": {"a": {"algo": "ppo"}, "ref": {"algo": "ppo"}}, "envs": ["E1"], "seeds": [0]}
    spec |= {"evaluation": {"freq": 50_000, "episodes": 1}, "reference": "ref", "thresholds": "reference"}
    (tmp_path / "studies" / "t.yml").write_text(yaml.safe_dump(spec))
    assert "--threshold-from-reference" in study.load_study("t", tmp_path / "studies").report_args()[0][1]
    (tmp_path / "studies" / "t.yml").write_text(yaml.safe_dump({**spec, "thresholds": "best"}))
    with pytest.raises(study.StudyError, match="or is 'reference'"):
        study.load_study("t", tmp_path / "studies")


@pytest.mark.slow
def test_runner_runs_cells_as_ray_tasks(tmp_path: Path) -> None:
    """--backend ray on a local single-node Ray instance with 2 CPUs: each run is a Ray task, its small files come
    back to the run folder, and its record (CPU seconds measured on the node, its load) is made as for a local run."""
    logs = tmp_path / "logs"
    args = ["--name", "tiny", "--algos", "ppo", "--envs", "CartPole-v1", "--seeds", "0", "1", "--logs", str(logs)]
    args += ["--n-timesteps", "1024", "--eval-freq", "512", "--eval-episodes", "2", "--jobs", "2", "--backend", "ray"]
    output = run_script("run.py", *args).stdout
    assert "2 done, 0 failed" in output
    for seed in (0, 1):
        folder = logs / "tiny" / f"ppo_CartPole-v1_s{seed}"
        done = json.loads((folder / "done.json").read_text())
        assert (done["status"], done["backend"], done["trained_timesteps"]) == ("done", "ray", 1024)
        assert 0 < done["cpu_seconds"] < 4 * done["wall_seconds"] and done["load_average"]["samples"] >= 2
        assert "Loading hyperparameters from" in benchmark_module("grid").read_log(folder)
        assert not list(folder.rglob("*.zip")) and not list(folder.rglob("*.monitor.csv"))  # left on the node
    records = benchmark_module("records")
    [record, _] = [json.loads(path.read_text()) for path in records.collect("tiny", logs, tmp_path / "records")]
    assert record["train_source"] == "progress.csv" and record["evaluations"]["timesteps"] == [512, 1024]

    # stopping the runner cancels the task, and the task stops its training process
    long = [*args[: args.index("--n-timesteps")], "--n-timesteps", "500000", *args[args.index("--eval-freq") :]]
    long[long.index("--name") + 1] = "long"
    with subprocess.Popen([sys.executable, str(BENCHMARKS / "run.py"), *long], stdout=subprocess.PIPE, text=True) as runner:
        deadline = time.monotonic() + TIMEOUT
        while time.monotonic() < deadline and not training_processes("sb3_pgx_cell_"):
            time.sleep(0.5)
        assert training_processes("sb3_pgx_cell_"), "the Ray task never started its training process"
        runner.terminate()
        assert runner.wait(timeout=TIMEOUT) == 130
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and training_processes("sb3_pgx_cell_"):
        time.sleep(0.5)
    assert not training_processes("sb3_pgx_cell_")


def training_processes(marker: str) -> list[int]:
    """Pids of `sb3_pgx train` processes whose command line holds ``marker`` (a Ray task's temporary folder)."""
    found = subprocess.run(["pgrep", "-f", f"sb3_pgx train .*{marker}"], capture_output=True, text=True).stdout
    return [int(pid) for pid in found.split()]


TUNING = {
    "title": "VPG and NPG on CartPole-v1",
    "variants": {
        "vpg": {"algo": "vpg", "overrides": {"n_envs": 1}},
        "npg": {"algo": "npg", "overrides": {"n_envs": 1}, "bounds": {"n_critic_updates": "5:6"}},
    },
    "envs": ["CartPole-v1"],
    **{"trials": 2, "budget": 256, "evaluations": 1, "eval_episodes": 2, "sampler": "random", "pruner": "none"},
    "bounds": {"n_steps_pow": "5:6"},
}


def write_tuning(folder: Path, name: str, spec: dict) -> None:
    folder.mkdir(exist_ok=True)
    (folder / f"{name}.yml").write_text(yaml.safe_dump(spec, sort_keys=False))


def test_a_tunings_workers_fill_every_variants_study_to_the_same_count_and_resume(tmp_path: Path) -> None:
    """Each (variant, env) study of a tuning file is filled by two real worker processes to the file's trial count;
    run again, it starts no worker."""
    import optuna

    tune = benchmark_module("tune")
    write_tuning(tmp_path / "tunings", "t", TUNING)
    tuning = tune.load_tuning("t", tmp_path / "tunings")
    logs = tmp_path / "logs"
    assert tune.run_tuning(tuning, logs) == 0
    for variant, env in tuning.pairs():
        trials = tune.open_study(tune.storage_path(logs, tuning, variant, env), tune.study_name(tuning, variant, env)).trials
        # (two workers finishing together may both have started one more trial)
        assert 2 <= sum(t.state.name == "COMPLETE" for t in trials) == len(trials) <= 3
        # the file's bounds reach every worker's sampler, a variant's own bounds its own workers only
        assert {t.distributions["n_steps_pow"] for t in trials} == {optuna.distributions.IntDistribution(5, 6)}
        if variant.label == "npg":
            assert {t.distributions["n_critic_updates"] for t in trials} == {optuna.distributions.IntDistribution(5, 6)}
    started = (logs / "t" / "vpg_CartPole-v1.json").read_text()
    assert tune.run_tuning(tuning, logs) == 0  # resumed: nothing left to run, no worker started
    assert (logs / "t" / "vpg_CartPole-v1.json").read_text() == started
    assert len(json.loads(started)["invocations"]) == 1


def test_a_tunings_records_rebuild_its_report(tmp_path: Path, capsys) -> None:
    """The records hold every trial without machine paths; the report, built from them alone, counts the trials
    within the budget and gives the best one's keywords through the algorithm's converter as rl-zoo3 reads them back;
    the check finds a report that its records do not rebuild; a resume starts only the workers the trials left need;
    a bad tuning file or variant names its key."""
    import optuna

    tune, study = benchmark_module("tune"), benchmark_module("study")
    write_tuning(tmp_path / "tunings", "t", TUNING)
    tuning = tune.load_tuning("t", tmp_path / "tunings")
    logs, records_dir, out = tmp_path / "logs", tmp_path / "records", tmp_path / "results"
    states = {"fail": optuna.trial.TrialState.FAIL, None: optuna.trial.TrialState.PRUNED}
    for (variant, env), values in zip(tuning.pairs(), ([20.0, "fail", None, 80.0], [50.0])):
        storage = tune.storage_path(logs, tuning, variant, env)
        storage.parent.mkdir(parents=True, exist_ok=True)
        journal = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(storage)))
        trials = optuna.create_study(study_name=tune.study_name(tuning, variant, env), storage=journal, direction="maximize")
        for value in values:
            trial = trials.ask()
            SAMPLERS[variant.algo][0](trial, 0)
            if isinstance(value, float):
                trials.tell(trial, value)
            else:
                trials.tell(trial, state=states[value])
        conf = BENCHMARKS.parent / "hyperparams" / "vpg.yml"
        bounds = [f"--bound={parameter}={text}" for parameter, text in tuning.bounds_of(variant)]
        worker = [sys.executable, "-m", "sb3_pgx", "--conf-file", str(conf), *bounds]
        tune.note_invocation(storage.with_suffix(".json"), [worker])

    # resuming: vpg has its 2 counted trials (the failed one does not count), npg 1 of 2: one worker, a new seed
    assert tune.run_tuning(tuning, logs, workers=2, dry_run=True) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == "vpg CartPole-v1: 3/2 trials, done"
    assert len(printed) == 2 and "--algo npg" in printed[1] and "--seed 1001 " in printed[1]
    assert " -optimize " in printed[1] and "--max-total-trials 2 " in printed[1] and "--hyperparams n_envs:1" in printed[1]
    assert " --bound=n_steps_pow=5:6 --bound=n_critic_updates=5:6 " in printed[1]
    with pytest.raises(study.StudyError, match=r"no variants \['nope'\]"):
        tune.run_tuning(tuning, logs, labels=["nope"], dry_run=True)
    # a resume with other bounds would mix two search spaces in one study
    write_tuning(tmp_path / "tunings", "t", {**TUNING, "bounds": {"n_steps_pow": "5:7"}})
    with pytest.raises(study.StudyError, match=r"npg on CartPole-v1 was started with other bounds"):
        tune.run_tuning(tune.load_tuning("t", tmp_path / "tunings"), logs, dry_run=True)
    write_tuning(tmp_path / "tunings", "t", TUNING)

    written = tune.collect(tuning, logs, records_dir)
    assert [path.name for path in written] == ["vpg_CartPole-v1.json", "npg_CartPole-v1.json"]
    text = written[0].read_text()
    assert str(tmp_path) not in text and str(BENCHMARKS.parent) not in text and sys.executable not in text
    record = json.loads(text)
    assert [t["state"] for t in record["trials"]] == ["COMPLETE", "FAIL", "PRUNED", "COMPLETE"]
    assert record["overrides"] == {"n_envs": "1"} and record["invocations"][0]["commit"]
    assert record["bounds"] == {"n_steps_pow": "5:6"}
    assert record["invocations"][0]["workers"] == [
        ["python", "-m", "sb3_pgx", "--conf-file", "hyperparams/vpg.yml", "--bound=n_steps_pow=5:6"]
    ]
    best = tune.best_trial(record, tuning.trials)
    assert best["number"] == 0  # trial 3 (80) is beyond the budget of 2 counted trials

    report = tune.report_tuning(tuning, out, records_dir).read_text()
    # trials, complete, pruned, failed, extra, best, median, hours, workers
    assert "| vpg | 2 | 1 | 1 | 1 | 1 | 20 | 20 |" in report and report.count("| 1 |\n") == 2
    assert "| npg | 1 (unfinished) | 1 | 0 | 0 | 0 | 50 | 50 |" in report
    assert "with `n_steps_pow` in `5:6` (`--bound`). Variant `npg` has bounds of its own" in report
    assert "(replacing the file's on the same parameter): `n_critic_updates` in `5:6`." in report
    assert json.loads(written[1].read_text())["bounds"] == {"n_steps_pow": "5:6", "n_critic_updates": "5:6"}
    keywords = SAMPLERS["vpg"][1](best["params"])
    entry = yaml.safe_load(report.split("Best trial of `vpg` (vpg, value 20):")[1].split("```")[1].removeprefix("yaml"))
    assert entry["CartPole-v1"]["n_steps"] == keywords["n_steps"]
    assert entry["CartPole-v1"]["vf_learning_rate"] == pytest.approx(keywords["vf_learning_rate"], rel=1e-7)
    assert (out / "tuning_t_CartPole-v1.png").is_file()

    assert tune.check_tuning(tuning, out, records_dir) == ""
    (out / "tuning_t.md").write_text(report.replace("| npg | 1", "| npg | 2"))
    assert tune.check_tuning(tuning, out, records_dir).startswith(
        "tuning_t.md differs from its rebuild in 2 line(s)"
    )  # one row: out, in
    assert tune.check_tuning(tuning, out, tmp_path / "none").startswith("cannot rebuild: no records")
    write_tuning(tmp_path / "tunings", "bad", {**TUNING, "sampler": "grid"})
    with pytest.raises(study.StudyError, match=r"'sampler' is one of \['tpe', 'random', 'auto'\], got 'grid'"):
        tune.load_tuning("bad", tmp_path / "tunings")
    write_tuning(tmp_path / "tunings", "bad", {**TUNING, "bounds": {"n_steps_pow": "6:5"}})
    with pytest.raises(study.StudyError, match="bounds: n_steps_pow: '6:5': LOW is above HIGH"):
        tune.load_tuning("bad", tmp_path / "tunings")
    write_tuning(tmp_path / "tunings", "bad", {**TUNING, "bounds": {"n_steps_pow": 310}})  # YAML's reading of 5:10
    with pytest.raises(study.StudyError, match=r"bounds: n_steps_pow: a quoted string"):
        tune.load_tuning("bad", tmp_path / "tunings")
    write_tuning(tmp_path / "tunings", "bad", {**TUNING, "variants": {"vpg": {"algo": "vpg", "bounds": {"n_steps_pow": 6}}}})
    with pytest.raises(study.StudyError, match=r"variant 'vpg': bounds: n_steps_pow: a quoted string"):
        tune.load_tuning("bad", tmp_path / "tunings")
    write_tuning(tmp_path / "tunings", "bad", {**TUNING, "trials": 0})
    with pytest.raises(study.StudyError, match="'trials' is a positive integer, got 0"):
        tune.load_tuning("bad", tmp_path / "tunings")


def test_a_tuning_whose_journal_is_gone_resumes_from_its_record(tmp_path: Path, capsys) -> None:
    """On a fresh checkout (records committed, no journal) the tuning rebuilds each study from its record and goes on
    where it stopped: the recorded trials keep their numbers, parameters, values and intermediate values, the one
    that was running counts as failed, and the workers fill only what is left. A record whose values the sampler no
    longer draws is refused, naming the trial."""
    import optuna

    tune, study, records = benchmark_module("tune"), benchmark_module("study"), benchmark_module("records")
    write_tuning(tmp_path / "tunings", "t", TUNING)
    tuning = tune.load_tuning("t", tmp_path / "tunings")
    logs, records_dir = tmp_path / "logs", tmp_path / "records"
    [(variant, env), _] = tuning.pairs()
    storage = tune.storage_path(logs, tuning, variant, env)
    storage.parent.mkdir(parents=True)
    journal = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(storage)))
    trials = optuna.create_study(study_name=tune.study_name(tuning, variant, env), storage=journal, direction="maximize")
    sample = bounded_sampler(zoo_sampler("vpg"), {"n_steps_pow": SearchBound.parse("5:6")})
    first = trials.ask()
    sample(first, 0, 1, {})
    first.report(7.0, 1)
    trials.tell(first, 9.0)
    sample(trials.ask(), 0, 1, {})  # (left running: its worker was killed)
    tune.note_invocation(storage.with_suffix(".json"), [[sys.executable, "-m", "sb3_pgx", "--bound=n_steps_pow=5:6"]])
    [path] = [p for p in tune.collect(tuning, logs, records_dir) if p.name.startswith("vpg")]
    before = json.loads(path.read_text())
    originals = trials.trials
    shutil.rmtree(logs)

    assert tune.run_tuning(tuning, logs, labels=["vpg"], dry_run=True, records_dir=records_dir) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == "vpg CartPole-v1: its journal would be rebuilt from its record"
    assert len(printed) == 2 and "--seed 1001 " in printed[1] and not logs.exists()  # one trial left, one worker

    assert tune.run_tuning(tuning, logs, labels=["vpg"], records_dir=records_dir) == 0
    assert "journal rebuilt from its record" in capsys.readouterr().out
    after = tune.build_record(tuning, variant, env, logs)
    assert [t["state"] for t in after["trials"]] == ["COMPLETE", "FAIL", "COMPLETE"]
    kept = ("number", "value", "params", "intermediate", "seconds")
    assert {k: after["trials"][0][k] for k in kept} == {k: before["trials"][0][k] for k in kept}
    assert after["trials"][1]["params"] == before["trials"][1]["params"]
    assert after["invocations"][0] == before["invocations"][0] and len(after["invocations"]) == 2
    # the rebuilt distributions are the bounded sampler's: the new trial joined the same search space
    resumed = tune.open_study(tune.storage_path(logs, tuning, variant, env), tune.study_name(tuning, variant, env))
    assert [t.distributions for t in resumed.trials[:2]] == [t.distributions for t in originals]
    assert {t.distributions["n_steps_pow"] for t in resumed.trials} == {optuna.distributions.IntDistribution(5, 6)}

    before["trials"][1]["params"]["n_steps_pow"] = 9  # outside the bounds
    records.write_record(path, before)
    shutil.rmtree(logs)
    for dry_run in (True, False, False):  # refused whole: no part of the study is left for the next run to resume
        with pytest.raises(study.StudyError, match=r"trial 1: n_steps_pow=9 lies outside the sampler's IntDistribution"):
            tune.run_tuning(tuning, logs, labels=["vpg"], dry_run=dry_run, records_dir=records_dir)
        assert not storage.exists() and not list(logs.rglob("*.rebuilding"))


def test_an_off_policy_tunings_record_replays_through_rl_zoo3s_sampler(tmp_path: Path) -> None:
    """rl-zoo3's own off-policy samplers (which read the HER flag) replay a record to the distributions and user
    attributes the trial had."""
    import optuna
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER

    tune = benchmark_module("tune")
    spec = {**TUNING, "variants": {"td3": {"algo": "td3"}}, "envs": ["Pendulum-v1"], "bounds": {"batch_size": "64,128"}}
    write_tuning(tmp_path / "tunings", "t", spec)
    tuning = tune.load_tuning("t", tmp_path / "tunings")
    [(variant, env)] = tuning.pairs()
    storage = tune.storage_path(tmp_path / "logs", tuning, variant, env)
    storage.parent.mkdir(parents=True)
    journal = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(storage)))
    trials = optuna.create_study(study_name=tune.study_name(tuning, variant, env), storage=journal, direction="maximize")
    sample = bounded_sampler(HYPERPARAMS_SAMPLER["td3"], {"batch_size": SearchBound.parse("64,128")})
    trial = trials.ask()
    sample(trial, 1, 1, {"using_her_replay_buffer": False, "her_kwargs": {}})
    trials.tell(trial, -150.0)
    [record] = [json.loads(path.read_text()) for path in tune.collect(tuning, tmp_path / "logs", tmp_path / "records")]
    [restored] = tune.restored_trials(tuning, variant, env, record)
    [original] = trials.trials
    # (a record keeps records.SIGNIFICANT_DIGITS significant digits)
    assert restored.distributions == original.distributions
    assert restored.user_attrs == pytest.approx(original.user_attrs, rel=1e-7)
    assert restored.params.keys() == original.params.keys() and restored.value == -150.0
    for name, value in original.params.items():
        assert restored.params[name] == (pytest.approx(value, rel=1e-7) if isinstance(value, float) else value), name


def test_tuned_values_read_back_as_rl_zoo3_reads_a_hyperparameter_file() -> None:
    from torch import nn

    tune = benchmark_module("tune")
    values = {"noise_type": None, "normalize": True, "learning_rate": 1e-05, "gamma": 0.9998766, "n_steps": 64}
    values |= {"clip_range": None, "ent_coef": 2.5e-06, "arch": "dual"}
    entry = yaml.safe_load("\n".join(f"{key}: {tune.zoo_value(value)}" for key, value in values.items()))
    assert entry == values
    policy_kwargs = {"net_arch": {"pi": [64], "vf": [64]}, "activation_fn": nn.ReLU, "ortho_init": False}
    text = yaml.safe_load(f"p: {tune.zoo_value(policy_kwargs)}")["p"]
    assert text == "dict(net_arch=dict(pi=[64], vf=[64]), activation_fn=nn.ReLU, ortho_init=False)"
    assert eval(text, {"nn": nn}) == policy_kwargs


def test_checking_one_tunings_report_checks_that_tuning_only(monkeypatch, capsys) -> None:
    command_line = benchmarks_command_line(monkeypatch)
    names = command_line.tune.tuning_names()
    assert len(names) >= 2
    assert command_line.main(["report", names[-1], "--check"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if line.startswith("tuning ")]
    assert len(lines) == 1 and lines[0].startswith(f"tuning {names[-1]}: ")


def test_a_record_of_another_schema_is_refused_by_studies_and_tunings(tmp_path: Path) -> None:
    records, tune = benchmark_module("records"), benchmark_module("tune")
    write_tuning(tmp_path / "tunings", "t", TUNING)
    tuning = tune.load_tuning("t", tmp_path / "tunings")
    for folder, name in ((tmp_path / "records" / "s", "run.json"), (tmp_path / "records" / "t", "vpg_CartPole-v1.json")):
        folder.mkdir(parents=True)
        (folder / name).write_text(json.dumps({"schema": "other/9"}))
    with pytest.raises(ValueError, match="schema 'other/9', this code reads 'sb3-pgx-run-record/"):
        records.load(tmp_path / "records", "s")
    with pytest.raises(ValueError, match="schema 'other/9', this code reads 'sb3-pgx-tuning-record/1'"):
        tune.load_records(tuning, tmp_path / "records")


def test_the_realistic_preset_is_taken_apart_one_disturbance_at_a_time(tmp_path: Path) -> None:
    """``path_following.py disturbances``: each condition differs from the whole preset (or from none) in one group of
    disturbances only, and the report lists each condition once, the undisturbed paths as the 1.00x."""
    from dataclasses import asdict

    from sb3_pgx.envs.disturbances import PRESETS, make_disturbances

    path_following = benchmark_module("path_following")
    conditions = path_following.disturbance_conditions()
    preset, none = asdict(PRESETS["realistic"]), asdict(make_disturbances({}))
    groups = path_following.DISTURBANCE_GROUPS
    assert set(groups["pose noise"]) == {"position_noise", "heading_noise"}
    assert {key for group in groups.values() for key in group} == {k for k in preset if preset[k] != none[k]}
    for name, group in groups.items():
        without = asdict(make_disturbances(conditions[f"the preset without {name}"]))
        alone = asdict(make_disturbances(conditions[f"{name} alone"]))
        assert {k for k in preset if without[k] != preset[k]} == set(group)
        assert {k for k in none if alone[k] != none[k]} == set(group)
    assert path_following.main(["disturbances", "--n-paths", "1", "--out", str(tmp_path)]) == 0
    table = [line for line in (tmp_path / "path_following_disturbances.md").read_text().splitlines() if line[:2] == "| "]
    assert [line.split(" | ")[0][2:] for line in table[1:]] == list(conditions)  # (after the header)
    assert table[1].split(" | ")[3] == "1.00x"


def test_final_returns_compare_as_a_ratio_only_when_both_are_positive() -> None:
    fmt = benchmark_module("report").fmt_return_vs
    assert fmt(np.array([3.0, 5.0]), np.array([2.0])) == "2.00x"
    assert fmt(np.array([-10.0]), np.array([40.0])) == "Δ -50.0"  # not -0.25x
    assert fmt(np.array([40.0]), np.array([-10.0])) == "Δ +50.0"
    assert fmt(np.array([]), np.array([1.0])) == "—"
