"""Path-following environments: kinematics, frames, paths, rewards, episodes, controllers, checkers, DDPG and the CLI."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from dataclasses import astuple
from pathlib import Path as FilePath

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3 import DDPG
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

import sb3_pgx.envs  # noqa: F401  (registers the envs)
from sb3_pgx.envs import (
    HAND_TUNED_GAINS,
    FeedbackLinearizedPIDController,
    FixedGainsPolicy,
    GainRanges,
    Path,
    PathFollowingEnv,
    PathFollowingPIDEnv,
    PIDGains,
    PurePursuitController,
    RewardWeights,
    UnicycleLimits,
    random_path,
    reward_terms,
    run_episode,
    summarize,
    to_robot_frame,
    to_world_frame,
    unicycle_step,
)
from sb3_pgx.envs.pid import feedback_linearization, pid_output, point_velocity
from sb3_pgx.envs.rendering import DISPLAY_VARIABLES, HumanViewer, display_available
from tests.envs import CHECKER_WARNINGS_FAIL

REPO = FilePath(__file__).resolve().parents[1]
ENV_CLASSES = [PathFollowingEnv, PathFollowingPIDEnv]


def drive(pose, speed, turn_rate, dt, steps, integrator):
    trace = [np.asarray(pose, dtype=float)]
    for _ in range(steps):
        trace.append(unicycle_step(trace[-1], speed, turn_rate, dt, integrator))
    return np.array(trace)


# -- kinematics and frames -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("integrator", ["exact", "rk4"])
def test_constant_speed_drives_straight_u_times_t(integrator):
    theta = 0.7
    trace = drive((1.0, -2.0, theta), 0.4, 0.0, 0.1, 25, integrator)
    displacement = trace[-1, :2] - trace[0, :2]
    np.testing.assert_allclose(displacement, 0.4 * 2.5 * np.array([math.cos(theta), math.sin(theta)]), atol=1e-12)
    np.testing.assert_allclose(trace[:, 2], theta)


@pytest.mark.parametrize(("integrator", "tolerance"), [("exact", 1e-12), ("rk4", 1e-6)])
@pytest.mark.parametrize("turn_rate", [0.8, -1.3])
def test_constant_speed_and_turn_rate_drive_a_circle_of_radius_u_over_omega(integrator, tolerance, turn_rate):
    speed, dt, start = 0.5, 0.05, np.array([0.3, 0.2, 0.4])
    radius = speed / abs(turn_rate)
    centre = start[:2] + speed / turn_rate * np.array([-math.sin(start[2]), math.cos(start[2])])
    trace = drive(start, speed, turn_rate, dt, 200, integrator)
    np.testing.assert_allclose(np.linalg.norm(trace[:, :2] - centre, axis=1), radius, atol=tolerance)
    # heading advances by ω·t (mod 2π) and the robot turns towards the side of sign(ω)
    np.testing.assert_allclose(np.cos(trace[-1, 2]), math.cos(start[2] + turn_rate * dt * 200), atol=1e-9)
    # a full turn of 2π/|ω| seconds comes back to the start
    full_turn = drive(start, speed, turn_rate, 2 * math.pi / abs(turn_rate) / 100, 100, integrator)
    np.testing.assert_allclose(full_turn[-1, :2], start[:2], atol=max(tolerance, 1e-9) * 100)
    np.testing.assert_allclose(full_turn[50, :2], 2 * centre - start[:2], atol=max(tolerance, 1e-9) * 100)


def test_exact_and_rk4_agree_for_small_steps():
    exact = drive((0, 0, 0), 0.5, 1.2, 0.01, 300, "exact")
    rk4 = drive((0, 0, 0), 0.5, 1.2, 0.01, 300, "rk4")
    np.testing.assert_allclose(exact[:, :2], rk4[:, :2], atol=1e-9)


def test_robot_frame_transform():
    pose = (1.0, 2.0, math.pi / 2)  # at (1, 2) facing +y
    np.testing.assert_allclose(to_robot_frame((1.0, 3.0), pose), (1.0, 0.0), atol=1e-12)  # straight ahead
    np.testing.assert_allclose(to_robot_frame((0.0, 2.0), pose), (0.0, 1.0), atol=1e-12)  # to the left
    np.testing.assert_allclose(to_robot_frame((2.0, 1.0), pose), (-1.0, -1.0), atol=1e-12)  # behind right
    points = np.random.default_rng(0).normal(size=(10, 2))
    np.testing.assert_allclose(to_world_frame(to_robot_frame(points, (0.3, -1, 2.5)), (0.3, -1, 2.5)), points, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(to_robot_frame(points, (0, 0, 1.1)), axis=1), np.linalg.norm(points, axis=1))


def test_action_scaling_to_physical_limits():
    limits = UnicycleLimits(max_speed=0.8, max_turn_rate=2.0, min_speed=-0.2)
    assert limits.command_from_action((-1, -1)) == pytest.approx((-0.2, -2.0))
    assert limits.command_from_action((1, 1)) == pytest.approx((0.8, 2.0))
    assert limits.command_from_action((0, 0.5)) == pytest.approx((0.3, 1.0))
    assert limits.command_from_action((5, -5)) == pytest.approx((0.8, -2.0))  # clipped
    np.testing.assert_allclose(limits.action_from_command(0.3, 1.0), (0.0, 0.5), atol=1e-7)


# -- paths ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(5))
def test_random_path_is_continuous_smooth_and_bounded(seed):
    path = random_path(np.random.default_rng(seed), length=6.0, max_curvature=1.2)
    t = np.linspace(0, 1, 20_001)
    points = path.position(t)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    # continuous, parametrised by normalised arc length: |dρ/dt| = L, so total length L
    assert steps.max() <= 6.0 / 20_000 * 1.001
    assert steps.sum() == pytest.approx(6.0, rel=1e-4)
    np.testing.assert_allclose(points[0], (0, 0), atol=1e-12)
    assert np.all(np.linalg.norm(points, axis=1) <= 6.0 + 1e-9)
    # the curvature bound holds and is reached by at least 30 % of it
    assert 0.3 * 1.2 - 1e-9 <= np.abs(path.curvatures).max() <= 1.2 + 1e-9
    # the tangent is the direction of motion and changes smoothly
    finite_difference = np.diff(points, axis=0) / np.diff(t)[:, None]
    np.testing.assert_allclose(finite_difference, path.velocity((t[1:] + t[:-1]) / 2), atol=1e-3 * 6.0)
    # outside [0, 1] the path is clipped to its ends
    np.testing.assert_allclose(path.position(1.5), path.position(1.0))
    np.testing.assert_allclose(path.position(-0.5), path.position(0.0))


def test_paths_are_random_but_reproducible_from_the_rng():
    a, b = random_path(np.random.default_rng(1)), random_path(np.random.default_rng(1))
    c = random_path(np.random.default_rng(2))
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.allclose(a.points, c.points)


def test_arc_path_and_projection():
    arc = Path.arc(radius=2.0, angle=math.pi)  # half circle turning left, centre (0, 2)
    np.testing.assert_allclose(arc.position(1.0), (0.0, 4.0), atol=1e-4)
    np.testing.assert_allclose(arc.curvature(0.5), 0.5)
    inside = arc.project((2.0 - 0.3, 2.0))  # 0.3 m towards the centre from the midpoint: left of the path
    assert inside.t == pytest.approx(0.5, abs=1e-4)
    assert inside.distance == pytest.approx(0.3, abs=1e-5) and inside.offset == pytest.approx(0.3, abs=1e-5)
    outside = arc.project((2.5, 2.0))
    assert outside.offset == pytest.approx(-0.5, abs=1e-5)
    # the window restricts the search
    assert arc.project((0.0, 4.0), 0.0, 0.5).t == pytest.approx(0.5)


# -- rewards -------------------------------------------------------------------------------------------------------

LIMITS = dict(max_speed=0.5, max_turn_rate=1.5, max_deviation=1.0)


def test_reward_components_signs_and_scale():
    w = RewardWeights(direction=2.0, distance=0.5, angular=0.1, success=10.0, failure=7.0)
    ahead = reward_terms(w, (1.0, 0.0), 0.5, 0.0, 0.0, **LIMITS)
    assert ahead.direction == pytest.approx(2.0) and ahead.distance == 0.0 and ahead.angular == 0.0
    assert ahead.total == pytest.approx(2.0)
    behind = reward_terms(w, (-1.0, 0.0), 0.5, 0.0, 0.0, **LIMITS)
    assert behind.direction == pytest.approx(-2.0)
    sideways = reward_terms(w, (0.0, 1.0), 0.5, 0.0, 0.0, **LIMITS)
    assert sideways.direction == pytest.approx(0.0, abs=1e-12)
    half = reward_terms(w, (1.0, 1.0), 0.25, 0.0, 0.0, **LIMITS)
    assert half.direction == pytest.approx(2.0 * 0.5 * math.sqrt(0.5))
    assert reward_terms(w, (1.0, 0.0), 0.0, 0.0, 0.0, **LIMITS).direction == 0.0  # standing still earns nothing
    far = reward_terms(w, (1.0, 0.0), 0.5, 0.0, 0.5, **LIMITS)
    assert far.distance == pytest.approx(-0.25)
    assert reward_terms(w, (1.0, 0.0), 0.5, 0.0, 3.0, **LIMITS).distance == pytest.approx(-0.5)  # capped at the bound
    turning = reward_terms(w, (1.0, 0.0), 0.0, -1.5, 0.0, **LIMITS)
    assert turning.angular == pytest.approx(0.1) and turning.total == pytest.approx(-0.1)  # the penalty is subtracted
    assert reward_terms(w, (1.0, 0.0), 0.0, 0.75, 0.0, **LIMITS).angular == pytest.approx(0.025)
    assert reward_terms(w, (1.0, 0.0), 0.0, 0.0, 0.0, success=True, **LIMITS).total == pytest.approx(10.0)
    assert reward_terms(w, (1.0, 0.0), 0.0, 0.0, 0.0, failure=True, **LIMITS).total == pytest.approx(-7.0)


def test_env_reward_is_the_sum_of_its_terms():
    env = PathFollowingEnv()
    env.reset(seed=3)
    for action in ([1.0, 0.0], [0.0, 1.0], [-1.0, -1.0], [0.5, -0.3]):
        _, reward, _, _, info = env.step(np.array(action, dtype=np.float32))
        terms = info["reward_direction"] + info["reward_distance"] - info["penalty_angular"] + info["reward_terminal"]
        assert reward == pytest.approx(terms)
        assert -1.0 <= info["reward_direction"] <= 1.0 and -0.5 <= info["reward_distance"] <= 0.0
        assert 0.0 <= info["penalty_angular"] <= 0.1
    assert info["penalty_angular"] == pytest.approx(0.1 * 0.3**2, rel=1e-5)


# -- episodes ------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("env_class", ENV_CLASSES)
def test_seeding_is_deterministic(env_class):
    def rollout(seed):
        env = env_class(observation="rich")
        obs, _ = env.reset(seed=seed)
        actions = np.random.default_rng(0).uniform(-1, 1, size=(30, env.action_space.shape[0])).astype(np.float32)
        observations = [obs] + [env.step(a)[0] for a in actions]
        return env.path.points, np.array(observations)

    path_a, obs_a = rollout(11)
    path_b, obs_b = rollout(11)
    path_c, _ = rollout(12)
    np.testing.assert_array_equal(path_a, path_b)
    np.testing.assert_array_equal(obs_a, obs_b)
    assert not np.allclose(path_a, path_c)


def test_same_seed_gives_the_same_path_and_start_on_both_envs_and_observations():
    starts = []
    for env in [cls(observation=obs) for cls in ENV_CLASSES for obs in ("target", "rich")]:
        env.reset(seed=5)
        starts.append((env.path.points, env.pose))
    for points, pose in starts[1:]:
        np.testing.assert_array_equal(points, starts[0][0])
        np.testing.assert_array_equal(pose, starts[0][1])


def test_observations_are_the_next_point_in_the_robot_frame():
    env = PathFollowingEnv(lookahead=0.5, start_position_noise=0.0, start_heading_noise=0.0)
    obs, info = env.reset(seed=0, options={"path": Path.straight(4.0, heading=1.0)})
    np.testing.assert_allclose(obs, (0.5, 0.0), atol=1e-5)  # on the path, facing along it: 0.5 m straight ahead
    assert info["progress"] == 0.0 and info["cross_track_error"] == pytest.approx(0.0, abs=1e-9)
    rich = PathFollowingEnv(observation="rich", n_lookahead=3, start_position_noise=0.0, start_heading_noise=0.0)
    obs, _ = rich.reset(seed=0, options={"path": Path.straight(4.0, heading=1.0)})
    np.testing.assert_allclose(obs, [0.5, 0, 1.0, 0, 1.5, 0, 0, 0, 0, 0], atol=1e-5)
    obs, _, _, _, info = rich.step(np.array([1.0, 1.0], dtype=np.float32))  # full speed, full left turn
    assert obs[6] > 0  # heading error: turned left of the path
    assert obs[7] > 0  # offset: now left of the path
    np.testing.assert_allclose(obs[8:], (0.5, 1.5), atol=1e-6)
    pose = rich.pose
    along = pose[:2] @ np.array([math.cos(1.0), math.sin(1.0)])
    assert info["progress"] == pytest.approx(along / 4.0, rel=1e-4) and 0 < info["progress"] < 0.05
    assert info["cross_track_error"] == pytest.approx(obs[7], abs=1e-6) and pose[2] == pytest.approx(1.15)


def test_success_termination_and_bonus():
    env = PathFollowingEnv(observation="rich", start_position_noise=0.0, start_heading_noise=0.0, success_reward=5.0)
    env.reset(seed=0, options={"path": Path.straight(1.0)})
    done, steps = False, 0
    while not done:
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        done, steps = terminated or truncated, steps + 1
    assert terminated and not truncated and info["is_success"]
    assert info["reward_terminal"] == 5.0 and reward > 5.0
    # the goal radius (0.2 m) is reached after 0.8 m at 0.05 m per step
    assert steps == 16 and info["time"] == pytest.approx(1.6)


def test_failure_termination_when_straying_beyond_the_bound():
    env = PathFollowingEnv(max_deviation=0.5, failure_penalty=4.0, start_position_noise=0.0, start_heading_noise=0.0)
    env.reset(seed=0, options={"path": Path.straight(5.0)})
    done = False
    while not done:
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 1.0], dtype=np.float32))
        done = terminated or truncated
    assert terminated and not truncated and not info["is_success"]
    assert info["cross_track_error"] > 0.5 and info["reward_terminal"] == -4.0 and reward < -4.0


def test_truncation_at_the_time_limit():
    env = PathFollowingEnv(time_limit=2.0)
    env.reset(seed=0)
    for step in range(1, 21):
        _, _, terminated, truncated, info = env.step(np.array([-1.0, 0.0], dtype=np.float32))  # stand still
        assert not terminated
        assert truncated == (step == 20)
    assert info["time"] == pytest.approx(2.0) and not info["is_success"]
    default = PathFollowingEnv(path_length=3.0, max_speed=0.5)
    default.reset(seed=0)
    assert default._max_steps == 220  # 2·3/0.5 + 10 s at 0.1 s


def test_warmup_curriculum_asks_for_a_goal_first():
    env = PathFollowingEnv(warmup_episodes=2, warmup_goal_distance=1.5)
    for _ in range(2):
        obs, info = env.reset()
        assert info["warmup"]
        assert env.path.length == pytest.approx(1.5)
        assert np.linalg.norm(obs) == pytest.approx(np.linalg.norm(env.pose[:2] - env.path.position(1.0)), abs=1e-5)
        controller = PurePursuitController.for_env(env)
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(controller.predict(obs)[0])
            done = terminated or truncated
        assert info["is_success"]
        assert np.linalg.norm(env.pose[:2] - env.path.position(1.0)) <= env.goal_radius
    _, info = env.reset()
    assert not info["warmup"] and env.path.length == pytest.approx(6.0)
    assert PathFollowingEnv().reset(options={"warmup": True})[1]["warmup"]


# -- PID environment and controller math ---------------------------------------------------------------------------


def test_feedback_linearization_moves_the_holonomic_point_as_asked():
    epsilon, heading, desired = 0.3, 0.9, np.array([0.2, -0.35])
    speed, turn_rate = feedback_linearization(desired, heading, epsilon)
    dt = 1e-6
    pose = np.array([1.0, 2.0, heading])
    new = unicycle_step(pose, float(speed), float(turn_rate), dt)

    def point(p):
        return p[:2] + epsilon * np.array([math.cos(p[2]), math.sin(p[2])])

    np.testing.assert_allclose((point(new) - point(pose)) / dt, desired, atol=1e-5)


def test_pid_output_and_point_velocity():
    gains = PIDGains(kp=2.0, ki=0.5, kd=0.1, epsilon=0.2)
    first, integral = pid_output(gains, 0.1, 0.0, np.nan, 0.1, 1.0)
    assert first == pytest.approx(2.0 * 0.1 + 0.5 * 0.01) and integral == pytest.approx(0.01)  # no derivative kick
    second, _ = pid_output(gains, 0.2, integral, 0.1, 0.1, 1.0)
    assert second == pytest.approx(2.0 * 0.2 + 0.5 * 0.03 + 0.1 * 1.0)
    assert pid_output(gains, 1.0, 0.95, 1.0, 0.1, 1.0)[1] == 1.0  # anti-windup
    # along a path heading +x: feed-forward along x, a positive (left) error is pushed back to -y
    np.testing.assert_allclose(point_velocity(0.0, 0.4, 0.3), (0.4, -0.3))


def test_pid_env_maps_actions_to_the_gain_ranges():
    env = PathFollowingPIDEnv(kp_range=(1.0, 3.0), ki_range=(0.0, 1.0), kd_range=(0.0, 0.5), epsilon_range=(0.1, 0.3))
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([-1.0, 1.0, 0.0, 0.0], dtype=np.float32))
    assert (info["kp"], info["ki"], info["kd"], info["epsilon"]) == pytest.approx((1.0, 1.0, 0.25, 0.2))
    fixed = FixedGainsPolicy.for_env(PathFollowingPIDEnv())
    env = PathFollowingPIDEnv()
    env.reset(seed=0)
    info = env.step(fixed.predict(np.zeros(2))[0])[-1]
    assert (info["kp"], info["ki"], info["kd"], info["epsilon"]) == pytest.approx(astuple(HAND_TUNED_GAINS), rel=1e-6)
    ranges = GainRanges(kp=(1.0, 3.0), ki=(0.0, 1.0), kd=(0.0, 0.5), epsilon=(0.1, 0.3))
    gains = PIDGains(2.5, 0.2, 0.1, 0.15)
    assert astuple(ranges.gains_from_action(ranges.action_from_gains(gains))) == pytest.approx(astuple(gains), rel=1e-6)


# -- classical controllers -----------------------------------------------------------------------------------------


def test_hand_tuned_pid_follows_a_straight_path_with_small_error():
    env = PathFollowingEnv(observation="rich")
    # start 5 cm left of the path and 0.5 rad off its heading
    start = {"path": Path.straight(5.0, heading=0.4), "pose": (-0.05 * math.sin(0.4), 0.05 * math.cos(0.4), 0.9)}
    obs, info = env.reset(seed=0, options=start)
    assert info["cross_track_error"] == pytest.approx(0.05) and obs[-4:-2] == pytest.approx((0.5, 0.05))
    controller = FeedbackLinearizedPIDController.for_env(env)
    state, errors, done = None, [], False
    while not done:
        action, state = controller.predict(obs, state=state, episode_start=np.array([not errors]))
        obs, _, terminated, truncated, info = env.step(action)
        errors.append(info["cross_track_error"])
        done = terminated or truncated
    assert info["is_success"]
    assert max(errors) < 0.15  # the initial transient
    assert max(errors[30:]) < 0.01  # after 3 s it sits on the path


def test_pure_pursuit_completes_an_easy_path():
    env = PathFollowingEnv(start_position_noise=0.0, start_heading_noise=0.0)
    result = run_episode(PurePursuitController.for_env(env), env, seed=0, options={"path": Path.arc(3.0, 1.5)})
    # the 4.5 m arc at full speed (0.5 m/s), cutting the corner by a few centimetres
    assert result.success and result.max_cross_track < 0.06 and result.mean_cross_track < 0.04
    assert result.duration == pytest.approx((4.5 - env.goal_radius) / 0.5, abs=0.3)


def test_pid_controller_needs_the_rich_observation():
    controller = FeedbackLinearizedPIDController(UnicycleLimits(), dt=0.1)
    with pytest.raises(ValueError, match="observation='rich'"):
        controller.predict(np.zeros(2, dtype=np.float32))


@pytest.mark.parametrize("name", ["pure pursuit", "pid", "fixed gains"])
def test_controllers_work_with_evaluate_policy_on_vec_envs(name):
    env_id, kwargs = ("PathFollowingPID-v0", {}) if name == "fixed gains" else ("PathFollowing-v0", {"observation": "rich"})
    vec_env = make_vec_env(env_id, n_envs=2, seed=0, env_kwargs=kwargs)
    controller = {
        "pure pursuit": PurePursuitController,
        "pid": FeedbackLinearizedPIDController,
        "fixed gains": FixedGainsPolicy,
    }[name].for_env(vec_env)
    episode_returns, _ = evaluate_policy(controller, vec_env, n_eval_episodes=4, return_episode_rewards=True)
    # a finished path is worth about 1 per step at full speed (some 115 steps) plus the bonus of 50
    assert min(episode_returns) > 140


def test_classical_controllers_are_good_on_random_paths():
    env = PathFollowingEnv(observation="rich")
    pid_env = PathFollowingPIDEnv()
    seeds = range(100, 105)
    for policy, on, error in [
        (PurePursuitController.for_env(env), env, 0.03),
        (FeedbackLinearizedPIDController.for_env(env), env, 0.015),
        (FixedGainsPolicy.for_env(pid_env), pid_env, 0.015),
    ]:
        metrics = summarize([run_episode(policy, on, seed=seed) for seed in seeds])
        assert metrics["completion_rate"] == 1.0
        assert metrics["mean_cross_track"] < error
        assert metrics["time_to_finish"] < 1.05 * (6.0 - env.goal_radius) / 0.5 + 1.0


# -- checkers, rendering, bad keywords -----------------------------------------------------------------------------


@pytest.mark.filterwarnings("ignore:render_mode='human' but no display or")  # (gymnasium's checker tries each mode)
@CHECKER_WARNINGS_FAIL  # (the mark above wins over it)
@pytest.mark.parametrize("env_id", ["PathFollowing-v0", "PathFollowingPID-v0"])
@pytest.mark.parametrize("observation", ["target", "rich"])
def test_gymnasium_and_sb3_env_checkers_pass(env_id, observation, monkeypatch):
    for variable in DISPLAY_VARIABLES:  # (no window from the checker's human-mode render, whatever the desktop)
        monkeypatch.delenv(variable, raising=False)
    gym_check_env(gym.make(env_id, observation=observation, render_mode="rgb_array").unwrapped)
    sb3_check_env(gym.make(env_id, observation=observation), warn=True)


@pytest.mark.parametrize("env_class", ENV_CLASSES)
def test_render_rgb_array(env_class):
    env = env_class(render_mode="rgb_array", render_size=120)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.shape == (120, 120, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 3  # path, robot and trace are drawn on the background
    env.close()
    with pytest.warns(UserWarning, match="render_mode"):
        assert PathFollowingEnv().render() is None


def test_human_rendering_needs_a_display_and_an_interactive_backend(monkeypatch):
    import matplotlib

    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setattr(matplotlib, "get_backend", lambda: "TkAgg")
    assert display_available()
    monkeypatch.setattr(matplotlib, "get_backend", lambda: "agg")  # e.g. MPLBACKEND=Agg beside a display
    assert not display_available()
    with pytest.warns(UserWarning, match="no display or no interactive matplotlib backend"):
        viewer = HumanViewer(fps=10)
    viewer.show(np.zeros((4, 4, 3), dtype=np.uint8))  # shows nothing, opens no figure
    assert viewer._figure is None
    if sys.platform.startswith("linux"):
        monkeypatch.setattr(matplotlib, "get_backend", lambda: "TkAgg")
        for variable in DISPLAY_VARIABLES:
            monkeypatch.delenv(variable, raising=False)
        assert not display_available()


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"max_speed": 0.0}, "max_speed"),
        ({"max_turn_rate": -1.0}, "max_turn_rate"),
        ({"min_speed": 0.5, "max_speed": 0.5}, "min_speed"),
        ({"dt": 0.0}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"integrator": "euler"}, "integrator"),
        ({"path_length": -3.0}, "path_length"),
        ({"max_curvature": -0.1}, "max_curvature"),
        ({"lookahead": 0.0}, "lookahead"),
        ({"observation": "image"}, "observation"),
        ({"observation": "rich", "n_lookahead": 0}, "n_lookahead"),
        ({"max_deviation": 0.0}, "max_deviation"),
        ({"start_position_noise": 1.0, "max_deviation": 1.0}, "start_position_noise"),
        ({"start_heading_noise": 4.0}, "start_heading_noise"),
        ({"time_limit": 0.0}, "time_limit"),
        ({"direction_weight": -1.0}, "direction_weight"),
        ({"warmup_episodes": -1}, "warmup_episodes"),
        ({"render_mode": "ascii"}, "render_mode"),
    ],
)
def test_bad_keywords_raise_value_error_naming_the_parameter(kwargs, name):
    for env_class in ENV_CLASSES:
        with pytest.raises(ValueError, match=name):
            env_class(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "name", "rule"),
    [
        ({"kp_range": (2.0, 1.0)}, "kp_range", "low < high"),
        ({"ki_range": (-1.0, 1.0)}, "ki_range", "0.0 <= low"),
        ({"kd_range": (0.5, 0.5)}, "kd_range", "low < high"),
        ({"epsilon_range": (0.0, 0.5)}, "epsilon_range", "0.0 < low"),
        ({"epsilon_range": 0.3}, "epsilon_range", "pair"),
        ({"reference_speed": 0.6}, "reference_speed", r"\(0.0, 0.5\]"),
        ({"integral_limit": 0.0}, "integral_limit", "> 0"),
    ],
)
def test_bad_pid_keywords_raise_value_error_with_the_range(kwargs, name, rule):
    with pytest.raises(ValueError, match=name) as error:
        PathFollowingPIDEnv(**kwargs)
    assert re.search(rule, str(error.value)), str(error.value)


# -- learning and the command line ---------------------------------------------------------------------------------


def test_tiny_ddpg_trains_saves_loads_and_predicts(tmp_path):
    env = gym.make("PathFollowing-v0")
    noise = OrnsteinUhlenbeckActionNoise(mean=np.zeros(2), sigma=0.3 * np.ones(2))
    model = DDPG("MlpPolicy", env, learning_starts=100, action_noise=noise, policy_kwargs=dict(net_arch=[32, 32]), seed=0)
    actor = [p.detach().clone() for p in model.actor.parameters()]
    model.learn(300)
    assert not all(th.equal(a, b) for a, b in zip(actor, model.actor.parameters())), "the actor did not train"
    assert model.num_timesteps == 300 and model.replay_buffer.size() == 300
    model.save(tmp_path / "ddpg")
    loaded = DDPG.load(tmp_path / "ddpg", env=env)
    obs, _ = env.reset(seed=0)
    action, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_allclose(action, model.predict(obs, deterministic=True)[0])
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)
    result = run_episode(loaded, env, seed=1)
    assert result.duration > 0 and np.isfinite(result.episode_return)


def test_cli_trains_ddpg_with_our_hyperparameters(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "sb3_pgx",
            "train",
            "--algo",
            "ddpg",
            "--env",
            "PathFollowing-v0",
            "-n",
            "300",
            "-f",
            str(tmp_path),
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    # ours (the repository's file, or the copy inside an installed wheel), not rl-zoo3's own ddpg.yml
    loading = [line for line in result.stdout.splitlines() if line.startswith("Loading hyperparameters from:")]
    assert len(loading) == 1 and loading[0].endswith("hyperparams/ddpg.yml"), loading
    assert "rl_zoo3" not in loading[0], loading
    assert "Applying ornstein-uhlenbeck noise" in result.stdout
    assert (tmp_path / "ddpg" / "PathFollowing-v0_1" / "PathFollowing-v0.zip").exists()


def test_examples_train_and_evaluate(tmp_path):
    def run(script, *args):
        result = subprocess.run(
            [sys.executable, str(REPO / "examples" / script), *args], cwd=tmp_path, capture_output=True, text=True, timeout=300
        )
        assert result.returncode == 0, result.stderr[-3000:]
        return result.stdout

    # 512 steps (256 of them gradient steps) keep this quick; the scripts take any budget
    trained = run("path_following_ddpg.py", "--timesteps", "512", "--eval-episodes", "2", "--out", "m")
    assert "m.zip: mean return" in trained and (tmp_path / "m.zip").exists()
    evaluated = run("path_following_evaluate.py", "m.zip", "--episodes", "2", "--png", "t.png")
    assert "mean return" in evaluated and "pure pursuit" in evaluated and "PID (hand-tuned)" in evaluated
    assert (tmp_path / "t.png").stat().st_size > 10_000


@pytest.mark.parametrize("algo", ["ppo", "ppg"])
def test_cli_evaluates_on_the_yaml_env_kwargs(algo, tmp_path, monkeypatch):
    """Our PathFollowingPID-v0 entries set ``env_kwargs`` (the rich observation); rl-zoo3 alone would build the
    evaluation env without them and crash at the first evaluation on the observation shape."""
    from sb3_pgx.cli import main

    monkeypatch.chdir(tmp_path)
    args = ["train", "--algo", algo, "--env", "PathFollowingPID-v0", "-n", "512", "-f", str(tmp_path)]
    args += ["--eval-freq", "256", "--eval-episodes", "1", "-params", "n_envs:1", "n_steps:256"]
    if algo == "ppg":
        args += ["n_policy_iterations:1", "aux_batch_size:256"]
    main(args)
    run = tmp_path / algo / "PathFollowingPID-v0_1"
    assert np.load(run / "evaluations.npz")["results"].shape[0] == 2
