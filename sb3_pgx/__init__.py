"""sb3-pgx: advanced policy-gradient methods for Stable-Baselines3."""

from sb3_pgx.ppg import PPG
from sb3_pgx.version import __version__

__all__ = ["PPG", "__version__"]
