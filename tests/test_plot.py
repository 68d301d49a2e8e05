"""``python -m sb3_pgx plot``: curves from rl-zoo3-style logs to PNG."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from sb3_pgx.plotting import align_curves, find_runs


def write_run(folder, algo, env, run_id, timesteps, returns):
    run = folder / algo / f"{env}_{run_id}"
    run.mkdir(parents=True)
    results = np.repeat(np.asarray(returns, dtype=float)[:, None], 3, axis=1)  # 3 episodes per evaluation
    np.savez(run / "evaluations.npz", timesteps=np.asarray(timesteps), results=results, ep_lengths=np.ones_like(results))


def test_plot_writes_png_from_tiny_logs(tmp_path):
    logs = tmp_path / "logs"
    write_run(logs, "ppg", "CartPole-v1", 1, [100, 200, 300], [10, 50, 90])
    write_run(logs, "ppg", "CartPole-v1", 2, [100, 200, 300], [20, 60, 100])
    write_run(logs, "ppo", "CartPole-v1", 1, [100, 200, 300], [5, 30, 70])
    runs = find_runs(logs)
    assert set(runs) == {("ppg", "CartPole-v1"), ("ppo", "CartPole-v1")}
    assert len(runs[("ppg", "CartPole-v1")]) == 2

    out = tmp_path / "curves"
    result = subprocess.run(
        [sys.executable, "-m", "sb3_pgx", "plot", "-f", str(logs), "-o", str(out), "--threshold", "80"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    png = out / "CartPole-v1.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    assert "ppg: 2 runs" in result.stdout

    empty = subprocess.run(
        [sys.executable, "-m", "sb3_pgx", "plot", "-f", str(tmp_path / "none"), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert empty.returncode == 1 and "no evaluations.npz" in empty.stdout


def test_align_curves_interpolates_to_the_shortest_run():
    steps, returns = align_curves(
        [(np.array([0, 10, 20]), np.array([0.0, 1.0, 2.0])), (np.array([0, 20]), np.array([0.0, 4.0]))]
    )
    np.testing.assert_array_equal(steps, [0, 10, 20])
    np.testing.assert_allclose(returns, [[0, 1, 2], [0, 2, 4]])
