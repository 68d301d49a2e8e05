"""What the core install promises: ``import sb3_pgx`` needs only SB3's stack, the command line says what is missing,
the robot environments register the way gymnasium users expect, and the code runs on the promised Python floor."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser, as a package (a dependency of pytest there)
    import tomli as tomllib

REPO = Path(__file__).resolve().parents[1]


def run_python(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300)


def test_import_sb3_pgx_loads_no_package_beyond_sb3_contrib():
    """The core import adds no third-party package (no rl-zoo3, Optuna, YAML, plotting) to what sb3-contrib loads."""
    probe = run_python(
        "import sys\n"
        "import sb3_contrib\n"
        "before = {m.split('.')[0] for m in sys.modules}\n"
        "import sb3_pgx\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} - before))\n"
    )
    assert probe.returncode == 0, probe.stderr
    assert probe.stdout.strip() == "['sb3_pgx']"


def test_core_import_does_not_register_the_environments():
    probe = run_python(
        "import gymnasium as gym, sb3_pgx\n"
        "print('PathFollowing-v0' in gym.registry)\n"
        "import sb3_pgx.envs\n"
        "print('PathFollowing-v0' in gym.registry, 'PathFollowingPID-v0' in gym.registry)\n"
    )
    assert probe.returncode == 0, probe.stderr
    assert probe.stdout.split() == ["False", "True", "True"]


def test_module_prefixed_env_id_registers_on_make():
    probe = run_python(
        "import gymnasium as gym\nenv = gym.make('sb3_pgx.envs:PathFollowing-v0')\nprint(env.observation_space.shape)\n"
    )
    assert probe.returncode == 0, probe.stderr
    assert probe.stdout.strip() == "(2,)"


@pytest.mark.parametrize("command", ["train", "enjoy", "evaluate", "plot"])
def test_command_line_without_the_zoo_extra_fails_in_one_line(command):
    # None in sys.modules makes `import rl_zoo3` raise ImportError, as when the extra is not installed
    probe = run_python(
        "import sys\n"
        "sys.modules['rl_zoo3'] = None\n"
        "from sb3_pgx.cli import main\n"
        f"main([{command!r}, '--algo', 'ppg', '--env', 'CartPole-v1'])\n"
    )
    assert probe.returncode == 2
    assert probe.stderr.strip().splitlines() == [
        'sb3_pgx: the command line needs rl-zoo3: install the zoo extra (pip install -e ".[zoo]" in a checkout)'
    ]


def test_core_dependencies_are_the_algorithm_stack_only():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    names = {dep.split(">")[0].split("<")[0].split("[")[0].split("=")[0].strip() for dep in project["dependencies"]}
    assert names == {"stable-baselines3", "sb3-contrib", "torch", "gymnasium", "numpy"}
    extras = project["optional-dependencies"]
    assert {"zoo", "box2d", "mujoco", "postgres", "docs", "all"} <= set(extras)
    assert any(dep.startswith("rl-zoo3") for dep in extras["zoo"])


def test_py_typed_marker_ships_with_the_package():
    assert (REPO / "sb3_pgx" / "py.typed").is_file()
    package_data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert "py.typed" in package_data["sb3_pgx"]


def test_code_runs_on_the_promised_python_floor():
    """vermin finds no language feature or standard-library name newer than ``requires-python``'s floor."""
    floor = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["requires-python"].removeprefix(">=")
    result = subprocess.run(
        [
            str(Path(sys.executable).with_name("vermin")),
            f"-t={floor}-",
            "--no-tips",
            "--violations",
            "--eval-annotations",
            "sb3_pgx",
            "tests",
            "benchmarks",
            "examples",
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_command_line_page_lists_every_bundled_entry():
    """docs/cli.md's table of bundled hyperparameter files names each file once with exactly its environments."""
    import re

    import yaml

    listed: dict[str, set[str]] = {}
    for line in (REPO / "docs" / "cli.md").read_text().splitlines():
        if line.startswith("| `hyperparams/"):
            files, envs = line.strip("|").split("|")
            for name in re.findall(r"`(?:hyperparams/)?(\w+\.yml)`", files):
                assert name not in listed, f"{name} is listed twice"
                listed[name] = {env.strip() for env in envs.split(",")}
    bundled = {path.name: set(yaml.safe_load(path.read_text())) for path in (REPO / "hyperparams").glob("*.yml")}
    assert listed == bundled
