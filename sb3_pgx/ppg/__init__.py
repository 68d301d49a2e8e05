from sb3_pgx.ppg.policies import CnnPolicy, MlpPolicy, MultiInputPolicy, PPGPolicy
from sb3_pgx.ppg.ppg import PPG

__all__ = ["PPG", "CnnPolicy", "MlpPolicy", "MultiInputPolicy", "PPGPolicy"]
