"""A mixin every sb3-pgx algorithm shares."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm as _Base
else:
    _Base = object


class ClassNamedLearn(_Base):
    """``learn`` whose tensorboard run is named after the class (SB3 writes one ``learn`` override per algorithm
    only for that). Put it first in the bases: ``class PPG(ClassNamedLearn, PPO)``."""

    default_log_interval: ClassVar[int] = 1

    def learn(
        self,
        total_timesteps: int,
        callback: Any = None,
        log_interval: int | None = None,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> Any:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=self.default_log_interval if log_interval is None else log_interval,
            tb_log_name=tb_log_name or type(self).__name__,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )
