"""A newcomer's first commands after installing, run for real and written down with their times.

Runs, in a fresh folder, the Getting-started commands one after the other: ``train`` on the bundled PPG entry for
LunarLander-v3 stopped by SIGTERM after ``--stop-after`` seconds (as ``timeout`` or a batch scheduler stops it), then
``enjoy``, ``evaluate`` and ``plot`` on what it saved. Each command's wall time, exit code and the lines a user
looks at (the end of its output) go into a markdown transcript.

    python benchmarks/first_hour.py --stop-after 120 --out benchmarks/results/first_hour.md
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from measurement import machine_line, publish

PROG = ["python", "-m", "sb3_pgx"]

#: (what it shows, command after ``python -m sb3_pgx``, how many closing lines of its output to keep)
STEPS: tuple[tuple[str, list[str], int], ...] = (
    ("train the main job, stopped by SIGTERM", ["train", "--algo", "ppg", "--env", "LunarLander-v3"], 4),
    (
        "watch it (here without a window)",
        ["enjoy", "--algo", "ppg", "--env", "LunarLander-v3", "-f", "logs/", "--no-render", "-n", "2000"],
        3,
    ),
    (
        "score it",
        ["evaluate", "logs/ppg/LunarLander-v3_1/LunarLander-v3.zip", "--env", "LunarLander-v3", "--n-episodes", "20"],
        3,
    ),
    ("plot its evaluations", ["plot", "-f", "logs/", "-o", "plots/", "--threshold", "200"], 2),
)


#: seconds a stopped ``train`` gets to save its model before it is killed
SAVE_GRACE = 60.0


def run(command: list[str], cwd: Path, stop_after: float | None) -> tuple[float, int, str]:
    """Wall seconds, exit code and combined output of one command; SIGTERM after ``stop_after`` seconds if given
    (as ``timeout`` sends it), SIGKILL if it has not exited ``SAVE_GRACE`` seconds later."""
    start = time.perf_counter()
    with subprocess.Popen(
        [sys.executable, *command[1:]], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    ) as process:
        try:
            output, _ = process.communicate(timeout=stop_after)
        except subprocess.TimeoutExpired:
            process.terminate()
            try:
                output, _ = process.communicate(timeout=SAVE_GRACE)
            except subprocess.TimeoutExpired:
                process.kill()
                output, _ = process.communicate()
    return time.perf_counter() - start, process.returncode, output


def closing_lines(output: str, count: int) -> list[str]:
    """The last ``count`` non-empty lines, without progress-bar redraws (carriage returns) or trailing spaces."""
    lines = [line.split("\r")[-1].rstrip() for line in output.split("\n")]  # (splitlines would split at \r too)
    return [line for line in lines if line.strip()][-count:]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-after", type=float, default=120.0, help="seconds before train gets SIGTERM (default 120)")
    parser.add_argument("--out", type=Path, help="also write the markdown transcript to this file")
    args = parser.parse_args(argv)
    if args.stop_after <= 0:
        parser.error("--stop-after must be > 0")

    lines = [
        "# The first commands, as they go",
        "",
        "The Getting-started commands run one after the other in an empty folder; `train` gets SIGTERM after "
        f"{args.stop_after:.0f} s. Times are wall-clock seconds of the whole command; output abridged to its last lines.",
        "",
    ]
    with tempfile.TemporaryDirectory(prefix="first_hour_") as tmp:
        for number, (what, command, keep) in enumerate(STEPS, start=1):
            full = [*PROG, *command]
            wall, code, output = run(full, Path(tmp), args.stop_after if number == 1 else None)
            shown = shlex.join(full) if number != 1 else f"timeout {args.stop_after:.0f} {shlex.join(full)}"
            print(f"{what}: {wall:.1f} s, exit code {code}", flush=True)
            lines += [
                f"{number}. **{what}**: {wall:.1f} s, exit code {code}",
                "",
                "   ```console",
                f"   $ {shown}",
                "   ...",
                *(f"   {line}" for line in closing_lines(output, keep)),
                "   ```",
                "",
            ]
            if number == 1:
                saved = sorted(p.name for p in (Path(tmp) / "logs" / "ppg" / "LunarLander-v3_1").glob("*.zip"))
                lines += [f"   Saved in `logs/ppg/LunarLander-v3_1/`: {', '.join(f'`{n}`' for n in saved) or 'nothing'}.", ""]
    lines.append(machine_line(f"load average {os.getloadavg()[0]:.2f} at the end; {time.strftime('%Y-%m-%d')}"))
    return publish(lines, "first_hour.py", argv, args.out)


if __name__ == "__main__":
    sys.exit(main())
