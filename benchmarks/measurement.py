"""What the one-off measurement scripts (``threads.py``, ``first_hour.py``) share: the machine line and the way a
report ends and is written."""

from __future__ import annotations

import os
import platform
import sys
from collections.abc import Sequence
from pathlib import Path


def machine_line(load: str) -> str:
    """``Machine: <CPUs>, <arch>, Python <version>; <load>.`` (what the timings depend on)."""
    return f"Machine: {os.cpu_count()} CPUs, {platform.machine()}, Python {platform.python_version()}; {load}."


def publish(lines: list[str], script: str, argv: Sequence[str] | None, out: Path | None) -> int:
    """End the report with the command that makes it again, print it, write it to ``out`` if given; exit code 0."""
    args = list(argv) if argv is not None else sys.argv[1:]
    report = "\n".join([*lines, "", f"Rebuild: `python benchmarks/{script} {' '.join(args)}`"]) + "\n"
    print(report)
    if out:
        out.write_text(report)
    return 0
