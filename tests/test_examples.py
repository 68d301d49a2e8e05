"""Every example script runs end to end (tiny budgets)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(script: str, *args: str, cwd: Path) -> str:
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout


@pytest.mark.parametrize(
    "script",
    ["ppg_lunarlander.py", "ppg_seed001_table5.py", "npg_linear_cartpole.py", "npg_hopper.py"],
)
def test_example_runs(script, tmp_path):
    assert "mean return" in run_example(script, "--timesteps", "2048", cwd=tmp_path)


def test_load_and_evaluate_example(tmp_path):
    run_example("ppg_lunarlander.py", "--timesteps", "2048", "--n-envs", "2", "--out", "m", cwd=tmp_path)
    assert "m.zip: mean return" in run_example("load_and_evaluate.py", "m.zip", "--episodes", "2", cwd=tmp_path)
