from sb3_contrib.trpo.policies import CnnPolicy, MlpPolicy, MultiInputPolicy

from sb3_pgx.npg.npg import NPG

__all__ = ["NPG", "CnnPolicy", "MlpPolicy", "MultiInputPolicy"]
