"""MinAtar (Young and Tian, "MinAtar: An Atari-Inspired Testbed for Thorough and Reproducible Reinforcement Learning
Experiments", 2019): five Atari-like games on a 10x10 grid, small enough for CPU benchmarks of pixel-based RL.

The ``minatar`` package (``pip install "sb3-pgx[minatar]"``) declares its gymnasium ids through an entry point that
gymnasium 1.x no longer loads, so they exist only after ``minatar.gym.register_envs()``. Importing
:mod:`sb3_pgx.envs` registers the same ids (``MinAtar/<Game>-v0``: the full action set, ``-v1``: each game's minimal
action set) when ``minatar`` is installed, without importing it until an env is made.

``reset(seed=...)`` reseeds a game's random state, but MinAtar's sticky actions (probability 0.1) keep the previous
episode's last action, so only a new env with a seed repeats an episode exactly.

Observations are ``Box(0, 1, (10, 10, channels), bool)``: one boolean channel per object kind, channels last. SB3's
image handling expects ``uint8`` pixels, so instead of a wrapper the features extractor
:class:`sb3_pgx.common.torch_layers.MinAtarCNN` takes the boolean grid as it is (SB3 passes it as floats 0/1) and
moves the channels first itself.
"""

from __future__ import annotations

import importlib.util

from gymnasium.envs.registration import register, registry

#: MinAtar's games, as ``(module name, gymnasium name)``
GAMES = (
    ("asterix", "Asterix"),
    ("breakout", "Breakout"),
    ("freeway", "Freeway"),
    ("seaquest", "Seaquest"),
    ("space_invaders", "SpaceInvaders"),
)


def minatar_env_ids() -> list[str]:
    """Every MinAtar id: ``MinAtar/<Game>-v0`` (full action set) and ``-v1`` (minimal action set)."""
    return [f"MinAtar/{name}-v{version}" for _, name in GAMES for version in (0, 1)]


def register_minatar_envs() -> bool:
    """Register the MinAtar ids with gymnasium, as ``minatar.gym.register_envs()`` does, when ``minatar`` is
    installed (it is imported only when an env is made); ``False`` when it is not installed."""
    if importlib.util.find_spec("minatar") is None:
        return False
    for game, name in GAMES:
        for version, minimal in ((0, False), (1, True)):
            env_id = f"MinAtar/{name}-v{version}"
            if env_id not in registry:
                register(id=env_id, entry_point="minatar.gym:BaseEnv", kwargs=dict(game=game, use_minimal_action_set=minimal))
    return True
