"""The path-following rewards: ``reward="shaped"`` (the default, below), ``"tracking"`` and ``"vector_field"``.

``reward="shaped"``: direction reward + distance reward − angular-velocity penalty (+ terminal bonus/penalty).

For one step in which the robot applied speed u and turn rate ω after being shown the target point
(x_r, y_r) (robot frame), and ended at cross-track error e:

* direction reward  ``w_dir · (u / u_max) · cos α`` with α = atan2(y_r, x_r) the bearing of the target:
  +w_dir when driving at full speed straight at the target, −w_dir driving away from it, 0 standing still;
* distance reward  ``−w_dist · min(e / e_max, 1)``: 0 on the path, −w_dist at the distance bound e_max;
* angular-velocity penalty  ``w_ang · (ω / ω_max)²``: 0 driving straight, w_ang turning at full rate
  (subtracted);
* terminal: ``+success_reward`` on reaching the end of the path, ``−failure_penalty`` on leaving the bound.

Because the distance term is never positive, standing still never pays, and the failure penalty stops the agent
from ending an episode on purpose; the direction term is what makes driving along the path worth it.

The success bonus should be about w_dir / (1 − γ) for the agent's discount γ (the default 50 matches w_dir = 1,
γ = 0.98): then reaching the end is worth what following on at full speed would be, so the value of a good policy
is about the same everywhere on the path. With a much smaller bonus the end of the path is worth less than its
middle, and since the observation of Micko, Lee and Suen's talk, (x_r, y_r), cannot tell how much path is left,
DDPG learned to crawl and stop just before the end (measured: 0 % completion after 50k steps with a bonus of 10,
100 % with 50).

``reward="tracking"`` (:func:`tracking_terms`) is the metric the benchmarks report, as a cost:
−e/``tracking_scale`` − w_ang·(ω/ω_max)² per step. It has no term that pays for progress, so it suits the
settings where a controller drives along the path and the agent only shapes how (``action_mode="residual"`` and
``PathFollowingPID-v0``). Leaving the bound costs ``failure_penalty`` plus what staying at the bound until the time
limit would have cost, so that ending an episode early never pays.

``reward="vector_field"`` (:func:`vector_field_terms`) rewards moving along a guidance vector field instead of
towards the shown point: the field points along the path and turns towards it with the offset, at the angle
χ = ψ_path − atan(k·offset) (Nelson, Barber, McLain and Beard, "Vector field path following for miniature air
vehicles", IEEE Transactions on Robotics 2007), and the direction term is the field's line integral over the
step's motion, w_dir·(F · Δp)/(u_max·dt). The distance and angular terms and the terminal ones are the shaped
reward's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sb3_pgx.common.checks import check_non_negative


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (all ≥ 0, dimensionless: each term is normalised to [-1, 1] first).

    :param direction: w_dir, weight of the direction reward
    :param distance: w_dist, weight of the distance reward
    :param angular: w_ang, weight of the angular-velocity penalty
    :param success: reward added on the step that reaches the end of the path
    :param failure: penalty subtracted on the step that leaves the distance bound
    """

    direction: float = 1.0
    distance: float = 0.5
    angular: float = 0.1
    success: float = 50.0
    failure: float = 10.0

    def __post_init__(self) -> None:
        check_non_negative("direction_weight", self.direction)
        check_non_negative("distance_weight", self.distance)
        check_non_negative("angular_weight", self.angular)
        check_non_negative("success_reward", self.success)
        check_non_negative("failure_penalty", self.failure)


@dataclass(frozen=True)
class RewardTerms:
    """The reward of one step split into its terms (``total`` is what the environment returns).

    :param direction: direction reward, in [-w_dir, w_dir]
    :param distance: distance reward, in [-w_dist, 0]
    :param angular: angular-velocity penalty, in [0, w_ang] (subtracted)
    :param terminal: +success, −failure or 0
    """

    direction: float
    distance: float
    angular: float
    terminal: float

    @property
    def total(self) -> float:
        return self.direction + self.distance - self.angular + self.terminal


def reward_terms(
    weights: RewardWeights,
    target: ArrayLike,
    speed: float,
    turn_rate: float,
    cross_track: float,
    *,
    max_speed: float,
    max_turn_rate: float,
    max_deviation: float,
    success: bool = False,
    failure: bool = False,
) -> RewardTerms:
    """The terms of one step's reward.

    :param weights: the weights
    :param target: the target point shown to the agent before the step, robot frame, in m
    :param speed: applied forward speed u in m/s
    :param turn_rate: applied turn rate ω in rad/s
    :param cross_track: distance e of the robot from the path after the step, in m
    :param max_speed: u_max in m/s (normalises the direction reward)
    :param max_turn_rate: ω_max in rad/s (normalises the penalty)
    :param max_deviation: e_max, the distance bound in m (normalises the distance reward)
    :param success: whether the step reached the end of the path
    :param failure: whether the step left the distance bound
    """
    x_r, y_r = np.asarray(target, dtype=np.float64).reshape(2)
    norm = float(np.hypot(x_r, y_r))
    cos_bearing = float(x_r / norm) if norm > 1e-9 else 1.0
    return RewardTerms(
        direction=weights.direction * float(np.clip(speed / max_speed, -1.0, 1.0)) * cos_bearing,
        distance=-weights.distance * min(float(cross_track) / max_deviation, 1.0),
        angular=weights.angular * min(float(turn_rate / max_turn_rate) ** 2, 1.0),
        terminal=weights.success * float(success) - weights.failure * float(failure),
    )


def tracking_terms(
    weights: RewardWeights,
    turn_rate: float,
    cross_track: float,
    *,
    tracking_scale: float,
    max_turn_rate: float,
    max_deviation: float,
    steps_left: int,
    failure: bool = False,
) -> RewardTerms:
    """The terms of one step's ``reward="tracking"``: the cost of cross-track error and turning (no progress term).

    :param weights: the weights (``angular`` and ``failure`` are used)
    :param turn_rate: commanded turn rate ω in rad/s
    :param cross_track: distance e of the robot from the path after the step, in m
    :param tracking_scale: the error in m that costs 1 per step
    :param max_turn_rate: ω_max in rad/s
    :param max_deviation: e_max in m
    :param steps_left: steps until the time limit after this one (priced at e_max on failure)
    :param failure: whether the step left the distance bound
    """
    failure_cost = weights.failure + steps_left * max_deviation / tracking_scale
    return RewardTerms(
        direction=0.0,
        distance=-min(float(cross_track), max_deviation) / tracking_scale,
        angular=weights.angular * min(float(turn_rate / max_turn_rate) ** 2, 1.0),
        terminal=-failure_cost * float(failure),
    )


def guidance_direction(path_heading: float, offset: float, gain: float) -> NDArray[np.float64]:
    """Unit vector of the guidance field at a point ``offset`` m left of a path heading ``path_heading`` rad.

    :param path_heading: the path's heading ψ at the closest point, in rad
    :param offset: signed distance from the path, in m (> 0: left of it)
    :param gain: k in 1/m: how sharply the field turns towards the path with the offset, > 0
    """
    chi = path_heading - math.atan(gain * offset)
    return np.array([math.cos(chi), math.sin(chi)])


def vector_field_terms(
    weights: RewardWeights,
    field_direction: ArrayLike,
    displacement: ArrayLike,
    turn_rate: float,
    cross_track: float,
    *,
    max_speed: float,
    max_turn_rate: float,
    max_deviation: float,
    dt: float,
    success: bool = False,
    failure: bool = False,
) -> RewardTerms:
    """The terms of one step's ``reward="vector_field"``.

    :param weights: the weights
    :param field_direction: unit guidance vector at the robot's position before the step (:func:`guidance_direction`)
    :param displacement: the robot's motion during the step, world frame, in m
    :param turn_rate: commanded turn rate ω in rad/s
    :param cross_track: distance e of the robot from the path after the step, in m
    :param max_speed: u_max in m/s
    :param max_turn_rate: ω_max in rad/s
    :param max_deviation: e_max in m
    :param dt: the time step in s
    :param success: whether the step reached the end of the path
    :param failure: whether the step left the distance bound
    """
    along = float(np.dot(np.asarray(field_direction, dtype=np.float64), np.asarray(displacement, dtype=np.float64)))
    # the shaped reward's distance, angular and terminal terms (at speed 0 its direction term is 0), then this one's
    shaped = reward_terms(
        weights, (1.0, 0.0), 0.0, turn_rate, cross_track, max_speed=max_speed, max_turn_rate=max_turn_rate,
        max_deviation=max_deviation, success=success, failure=failure,
    )  # fmt: skip
    return replace(shaped, direction=weights.direction * float(np.clip(along / (max_speed * dt), -1.0, 1.0)))
