"""Command line: ``python -m sb3_pgx train|enjoy ...`` (also installed as ``sb3-pgx``).

Both commands are rl-zoo3's own ``train()``/``enjoy()``; we only register our algorithms first and,
when no ``--conf-file`` is given, point ``train`` at our bundled ``hyperparams/<algo>.yml`` if one
exists (otherwise rl-zoo3 uses its own file, so ``--algo ppo`` behaves exactly as in the zoo).
Every other flag is passed through untouched.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

USAGE = """usage: python -m sb3_pgx <command> [zoo options]

commands:
  train   train an agent (rl-zoo3 train; see `python -m sb3_pgx train --help`)
  enjoy   run a trained agent (rl-zoo3 enjoy; see `python -m sb3_pgx enjoy --help`)
  evaluate MODEL.zip --env ENV  load any saved model (ours or SB3's) and print its mean return
  plot    learning curves (mean ± std over seeds) from rl-zoo3 logs to PNG
"""


def _algo_from_argv(argv: Sequence[str]) -> str:
    """The value of ``--algo`` in ``argv`` (``ppo`` when absent, as in rl-zoo3)."""
    for i, arg in enumerate(argv):
        if arg == "--algo" and i + 1 < len(argv):
            return argv[i + 1]
        if arg.startswith("--algo="):
            return arg.split("=", 1)[1]
    return "ppo"


def _env_from_argv(argv: Sequence[str]) -> str | None:
    for i, arg in enumerate(argv):
        if arg == "--env" and i + 1 < len(argv):
            return argv[i + 1]
        if arg.startswith("--env="):
            return arg.split("=", 1)[1]
    return None


def _has_conf_file(argv: Sequence[str]) -> bool:
    return any(arg in ("-conf", "--conf-file") or arg.startswith("--conf-file=") for arg in argv)


def with_default_conf_file(argv: Sequence[str]) -> list[str]:
    """Append ``--conf-file`` pointing at our bundled YAML for ``--algo`` unless the user gave one.

    For an algorithm that rl-zoo3 also ships a file for (e.g. ``ppo``, ``ddpg``), ours is used only when it has an
    entry for ``--env`` (or a ``default``); every other env keeps the zoo's own settings.
    """
    import yaml

    from sb3_pgx.zoo import ZOO_ALGOS, bundled_hyperparams

    args = list(argv)
    if _has_conf_file(args):
        return args
    algo = _algo_from_argv(args)
    conf = bundled_hyperparams(algo)
    if conf is None:
        return args
    if algo not in ZOO_ALGOS:
        entries = yaml.safe_load(conf.read_text()) or {}
        if _env_from_argv(args) not in entries and "default" not in entries:
            return args
    return [*args, "--conf-file", str(conf)]


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m sb3_pgx`` and the ``sb3-pgx`` console script."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(USAGE)
        sys.exit(0 if args else 2)
    command, rest = args[0], args[1:]

    from sb3_pgx.zoo import register_algorithms

    register_algorithms()
    if command == "train":
        from rl_zoo3.train import train

        sys.argv = ["sb3_pgx train", *with_default_conf_file(rest)]
        train()
    elif command == "enjoy":
        from rl_zoo3.enjoy import enjoy

        sys.argv = ["sb3_pgx enjoy", *rest]
        enjoy()
    elif command == "evaluate":
        from sb3_pgx.evaluate import main as evaluate_main

        sys.exit(evaluate_main(rest))
    elif command == "plot":
        from sb3_pgx.plotting import main as plot_main

        sys.exit(plot_main(rest))
    else:
        print(f"sb3_pgx: unknown command {command!r}\n\n{USAGE}", file=sys.stderr)
        sys.exit(2)
