"""Path-following options: residual gains and residual (u, ω) actions, the full observation, disturbances,
obstacles, and the tracking and vector-field rewards."""

from __future__ import annotations

import math
from dataclasses import astuple

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from sb3_pgx.envs import (
    DISTURBANCE_PRESETS,
    HAND_TUNED_GAINS,
    Disturbances,
    DriveTrain,
    FeedbackLinearizedPIDController,
    FixedGainsPolicy,
    Obstacles,
    Path,
    PathFollowingEnv,
    PathFollowingPIDEnv,
    PIDGains,
    PurePursuitController,
    ResidualGains,
    run_episode,
)
from sb3_pgx.envs.disturbances import make_disturbances
from sb3_pgx.envs.mujoco_robot import WHEEL_BASE, MujocoDifferentialDrive
from sb3_pgx.envs.pid import MUJOCO_TUNED_GAINS
from sb3_pgx.envs.rewards import guidance_direction
from tests.envs import CHECKER_WARNINGS_FAIL


def rollout(env: gym.Env, policy, seed: int) -> tuple[np.ndarray, list[dict]]:
    """Trajectory and infos of one episode of ``policy`` (a callable obs -> action, or a controller)."""
    obs, _ = env.reset(seed=seed)
    state, infos, done = None, [], False
    while not done:
        if callable(policy):
            action = policy(obs)
        else:
            action, state = policy.predict(obs, state=state, episode_start=np.array([not infos]))
        obs, _, terminated, truncated, info = env.step(action)
        infos.append(info)
        done = terminated or truncated
    return env.unwrapped.trajectory, infos


def zero(env: gym.Env):
    return lambda obs: np.zeros(env.action_space.shape, dtype=np.float32)


# -- residual gains ------------------------------------------------------------------------------------------------


def test_residual_gains_are_the_nominal_ones_at_zero_and_multiply_on_a_log_scale():
    residual = ResidualGains(HAND_TUNED_GAINS, factor=2.0)
    assert residual.gains_from_action(np.zeros(4)) == HAND_TUNED_GAINS  # exactly, not approximately
    assert astuple(residual.gains_from_action(np.ones(4))) == pytest.approx(tuple(2 * g for g in astuple(HAND_TUNED_GAINS)))
    assert astuple(residual.gains_from_action(-np.ones(4))) == pytest.approx(tuple(g / 2 for g in astuple(HAND_TUNED_GAINS)))
    half = residual.gains_from_action(np.full(4, 0.5))
    assert half.kp == pytest.approx(HAND_TUNED_GAINS.kp * math.sqrt(2))
    assert astuple(residual.gains_from_action(np.full(4, 7.0))) == astuple(residual.gains_from_action(np.ones(4)))  # clipped
    np.testing.assert_array_equal(residual.action_from_gains(HAND_TUNED_GAINS), np.zeros(4))
    gains = PIDGains(kp=5.0, ki=0.2, kd=0.15, epsilon=0.12)
    assert astuple(residual.gains_from_action(residual.action_from_gains(gains))) == pytest.approx(astuple(gains), rel=1e-6)


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"nominal_gains": PIDGains(kp=4.0, ki=0.0, kd=0.1, epsilon=0.1)}, "nominal_gains.ki must be > 0"),
        ({"residual_factor": 1.0}, "residual_factor must be a finite number > 1"),
        ({"residual_factor": float("inf")}, "residual_factor must be a finite number > 1"),
        ({"nominal_gains": (4.0, 0.3, 0.1, 0.1)}, "nominal_gains must be a PIDGains"),
    ],
)
def test_residual_gain_keywords_are_checked(keywords, message):
    with pytest.raises((ValueError, TypeError), match=message):
        PathFollowingPIDEnv(action_mode="residual", **keywords)


def test_zero_residual_gains_drive_exactly_as_the_fixed_gains():
    residual = PathFollowingPIDEnv(action_mode="residual")
    absolute = PathFollowingPIDEnv()
    assert FixedGainsPolicy.for_env(residual).action.tolist() == [0.0, 0.0, 0.0, 0.0]
    for seed in (0, 1, 2):
        zero_trace, infos = rollout(residual, zero(residual), seed)
        assert (infos[0]["kp"], infos[0]["ki"], infos[0]["kd"], infos[0]["epsilon"]) == astuple(HAND_TUNED_GAINS)
        fixed_trace, _ = rollout(absolute, FixedGainsPolicy.for_env(absolute), seed)
        # the absolute env reaches the hand-tuned gains through a float32 action: equal to rounding
        assert zero_trace.shape == fixed_trace.shape
        np.testing.assert_allclose(zero_trace, fixed_trace, atol=1e-5)
        assert infos[-1]["is_success"]


def test_residual_factor_takes_numpy_numbers():
    assert PathFollowingPIDEnv(action_mode="residual", residual_factor=np.float32(3.0)).gain_map.factor == 3.0


def test_residual_gains_change_the_trajectory():
    env = PathFollowingPIDEnv(action_mode="residual")
    base, _ = rollout(env, zero(env), 0)
    stiffer, infos = rollout(env, lambda obs: np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), 0)
    assert infos[0]["kp"] == pytest.approx(2 * HAND_TUNED_GAINS.kp)
    assert not np.allclose(base[: len(stiffer)], stiffer[: len(base)])


# -- residual (u, ω) -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("base_controller", "controller"), [("pid", FeedbackLinearizedPIDController), ("pure_pursuit", PurePursuitController)]
)
def test_zero_residual_drives_as_the_base_controller(base_controller, controller):
    residual = PathFollowingEnv(action_mode="residual", base_controller=base_controller)
    rich = PathFollowingEnv(observation="rich")
    for seed in (0, 1):
        zero_trace, infos = rollout(residual, zero(residual), seed)
        trace, _ = rollout(rich, controller.for_env(rich), seed)
        assert zero_trace.shape == trace.shape
        # the controller outside the env reads float32 observations, the one inside float64: equal to rounding
        np.testing.assert_allclose(zero_trace, trace, atol=1e-4)
        assert infos[-1]["is_success"]


def test_a_residual_moves_the_command_by_at_most_its_scale():
    env = PathFollowingEnv(action_mode="residual", residual_scale=0.2)
    limits = env.limits
    env.reset(seed=3)
    base_env = PathFollowingEnv(action_mode="residual", residual_scale=0.2)
    base_env.reset(seed=3)
    _, _, _, _, info = env.step(np.array([-1.0, 1.0], dtype=np.float32))
    _, _, _, _, base = base_env.step(np.zeros(2, dtype=np.float32))
    speed_step = 0.2 * (limits.max_speed - limits.min_speed) / 2
    assert base["speed"] - info["speed"] == pytest.approx(min(speed_step, base["speed"] - limits.min_speed))
    turn_step = 0.2 * limits.max_turn_rate
    assert info["turn_rate"] - base["turn_rate"] == pytest.approx(min(turn_step, limits.max_turn_rate - base["turn_rate"]))


def test_tracking_reward_needs_a_controller_that_drives():
    with pytest.raises(ValueError, match="reward='tracking' pays nothing for progress"):
        PathFollowingEnv(reward="tracking")
    PathFollowingEnv(reward="tracking", action_mode="residual")
    PathFollowingPIDEnv(reward="tracking")


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"action_mode": "delta"}, "action_mode must be one of"),
        ({"base_controller": "mpc"}, "base_controller must be one of"),
        ({"residual_scale": 0.0}, "residual_scale"),
        ({"residual_scale": 1.5}, "residual_scale"),
        ({"reward": "sparse"}, "reward must be one of"),
        ({"tracking_scale": 0.0}, "tracking_scale"),
        ({"vector_field_gain": -1.0}, "vector_field_gain"),
        ({"n_obstacles": -1}, "n_obstacles"),
        ({"obstacle_radius": (0.2, 0.1)}, "obstacle_radius"),
        ({"obstacle_offset": -0.1}, "obstacle_offset"),
        ({"robot_radius": 0.0}, "robot_radius"),
        ({"disturbances": "windy"}, "disturbances must be None, one of"),
        ({"disturbances": {"slip": 1.0}}, "slip must be in"),
        ({"disturbances": {"gusts": 1.0}}, r"disturbances: unknown key\(s\) \['gusts'\]"),
        ({"disturbances": {"parameter_mismatch": 0.6}}, "parameter_mismatch"),
        ({"disturbances": {"max_wheel_speed": 0}}, "max_wheel_speed"),
        ({"disturbances": 3}, "disturbances must be None, a preset name"),
    ],
)
def test_bad_option_values_name_the_keyword(keywords, message):
    with pytest.raises((ValueError, TypeError), match=message):
        PathFollowingEnv(**keywords)


# -- the full observation ------------------------------------------------------------------------------------------


def test_full_observation_adds_curvature_ahead_and_the_offset_rate():
    env = PathFollowingEnv(observation="full", n_lookahead=3)
    rich = PathFollowingEnv(observation="rich", n_lookahead=3)
    assert env.observation_space.shape == (6 + 3 + 1 + 4,)
    obs, _ = env.reset(seed=5)
    rich_obs, _ = rich.reset(seed=5)
    np.testing.assert_array_equal(obs[:6], rich_obs[:6])
    np.testing.assert_array_equal(obs[-4:], rich_obs[-4:])
    assert obs[9] == 0.0  # no rate before the first step
    for _ in range(5):
        previous = obs
        obs, *_ = env.step(np.array([1.0, 0.3], dtype=np.float32))
    ahead = env.progress + np.arange(1, 4) * env.lookahead / env.path.length
    np.testing.assert_allclose(obs[6:9], env.path.curvature(np.minimum(ahead, 1.0)), atol=1e-6)
    assert obs[9] == pytest.approx((obs[-3] - previous[-3]) / env.dt, abs=1e-4)


# -- disturbances ----------------------------------------------------------------------------------------------------


def test_a_drive_train_without_effects_passes_the_command_through():
    drive = DriveTrain(Disturbances(), max_speed=0.5, dt=0.1)
    drive.reset(np.random.default_rng(0))
    assert drive.apply(0.4, -1.2) == pytest.approx((0.4, -1.2))


def test_lag_acceleration_saturation_and_slip_follow_their_definitions():
    dt = 0.1
    lagged = DriveTrain(Disturbances(actuation_lag=0.2), max_speed=0.5, dt=dt)
    lagged.reset(np.random.default_rng(0))
    assert lagged.apply(0.4, 0.0)[0] == pytest.approx(0.4 * (1 - math.exp(-dt / 0.2)))

    bounded = DriveTrain(Disturbances(max_acceleration=1.0), max_speed=0.5, dt=dt)
    bounded.reset(np.random.default_rng(0))
    assert bounded.apply(0.5, 0.0)[0] == pytest.approx(1.0 * dt)  # 0.1 m/s after one step
    assert bounded.apply(0.5, 0.0)[0] == pytest.approx(2 * 1.0 * dt)

    saturated = DriveTrain(Disturbances(max_wheel_speed=8.0, wheel_radius=0.05, wheel_base=0.3), max_speed=0.5, dt=dt)
    saturated.reset(np.random.default_rng(0))
    speed, turn = saturated.apply(0.5, 1.5)  # outer wheel (0.5 + 0.225) / 0.05 = 14.5 rad/s > 8
    assert turn / speed == pytest.approx(1.5 / 0.5)  # the arc is kept
    assert (speed + turn * 0.15) / 0.05 == pytest.approx(8.0)

    slipping = DriveTrain(Disturbances(slip=0.2), max_speed=0.5, dt=dt)
    slipping.reset(np.random.default_rng(0))
    assert slipping.apply(0.25, 1.0) == pytest.approx((0.25, 1.0 * (1 - 0.2 * 0.5)))


def test_mismatched_robot_parameters_stay_within_their_bound_and_change_the_motion():
    drive = DriveTrain(Disturbances(parameter_mismatch=0.1), max_speed=0.5, dt=0.1)
    radii, bases = [], []
    for seed in range(50):
        drive.reset(np.random.default_rng(seed))
        radii.append(drive.wheel_radius / 0.05)
        bases.append(drive.wheel_base / 0.3)
    assert 0.9 <= min(radii) < 0.95 and 1.05 < max(radii) <= 1.1
    assert 0.9 <= min(bases) < 0.95 and 1.05 < max(bases) <= 1.1
    speed, turn = drive.apply(0.4, 1.0)
    assert speed == pytest.approx(0.4 * drive.wheel_radius / 0.05)
    assert turn == pytest.approx(1.0 * (drive.wheel_radius / 0.05) * (0.3 / drive.wheel_base))


def test_disturbance_presets_and_dicts():
    realistic = DISTURBANCE_PRESETS["realistic"]
    assert make_disturbances("realistic") is realistic
    assert make_disturbances(None) is None
    custom = make_disturbances({"preset": "realistic", "slip": 0.3})
    assert custom.slip == 0.3 and custom.actuation_lag == realistic.actuation_lag
    assert make_disturbances({"position_noise": 0.01}) == Disturbances(position_noise=0.01)


def test_disturbances_keep_the_path_of_a_seed_and_are_reproducible():
    nominal = PathFollowingPIDEnv()
    disturbed = PathFollowingPIDEnv(disturbances="realistic")
    policy = FixedGainsPolicy.for_env(nominal)
    nominal_trace, _ = rollout(nominal, policy, 4)
    disturbed_trace, infos = rollout(disturbed, policy, 4)
    np.testing.assert_array_equal(nominal.path.points, disturbed.path.points)
    np.testing.assert_array_equal(nominal_trace[0], disturbed_trace[0])
    assert not np.allclose(nominal_trace[: len(disturbed_trace)][-5:], disturbed_trace[: len(nominal_trace)][-5:])
    assert {"true_speed", "true_turn_rate"} <= set(infos[0])
    again, _ = rollout(PathFollowingPIDEnv(disturbances="realistic"), policy, 4)
    np.testing.assert_array_equal(disturbed_trace, again)


def test_sensor_noise_moves_the_observation_not_the_metric():
    quiet = PathFollowingEnv(observation="rich")
    noisy = PathFollowingEnv(observation="rich", disturbances={"position_noise": 0.05, "heading_noise": 0.05})
    obs_quiet, _ = quiet.reset(seed=2)
    obs_noisy, _ = noisy.reset(seed=2)
    assert not np.allclose(obs_quiet, obs_noisy)
    for _ in range(20):  # the same actions: the robot moves the same, whatever its sensors report
        action = np.array([0.8, 0.1], dtype=np.float32)
        obs_quiet, _, _, _, info_quiet = quiet.step(action)
        obs_noisy, _, _, _, info_noisy = noisy.step(action)
        assert info_quiet["cross_track_error"] == info_noisy["cross_track_error"]
        assert info_quiet["reward_distance"] == info_noisy["reward_distance"]
        assert not np.allclose(obs_quiet, obs_noisy)
    np.testing.assert_array_equal(quiet.pose, noisy.pose)


def test_mujoco_time_step_must_be_whole_physics_steps():
    with pytest.raises(ValueError, match="dt must be a multiple of the MuJoCo robot's timestep"):
        PathFollowingEnv(robot="mujoco", dt=0.0123)
    PathFollowingEnv(robot="mujoco", dt=0.05)


def test_the_mujoco_env_pickles():
    import pickle

    env = PathFollowingEnv(robot="mujoco")
    env.reset(seed=0)
    copy = pickle.loads(pickle.dumps(env))
    action = np.array([1.0, 0.2], dtype=np.float32)
    np.testing.assert_array_equal(env.step(action)[0], copy.step(action)[0])


def test_the_realistic_preset_costs_the_fixed_gains_accuracy():
    errors = {}
    for name, disturbances in (("nominal", None), ("realistic", "realistic")):
        env = PathFollowingPIDEnv(disturbances=disturbances)
        results = [run_episode(FixedGainsPolicy.for_env(env), env, seed=seed) for seed in range(5)]
        assert all(r.success for r in results)
        errors[name] = np.mean([r.mean_cross_track for r in results])
    assert errors["realistic"] > 1.5 * errors["nominal"]


# -- obstacles -------------------------------------------------------------------------------------------------------


def test_obstacles_are_placed_along_the_path_and_sensed_nearest_first():
    path = Path.straight(6.0)
    obstacles = Obstacles.along(np.random.default_rng(0), path, 20, (0.1, 0.2), 0.3)
    assert np.all(np.abs(obstacles.centres[:, 1]) <= 0.3)
    assert np.all(obstacles.centres[:, 0] >= 0.25 * 6.0 - 1e-9) and np.all(obstacles.centres[:, 0] <= 6.0 + 1e-9)
    assert np.all((obstacles.radii >= 0.1) & (obstacles.radii <= 0.2))
    pose = np.array([3.0, 0.0, math.pi / 2])  # facing +y: robot-frame x is world y
    rows = obstacles.sensed(pose, 3, 2.0)
    distances = np.hypot(rows[:, 0], rows[:, 1])
    assert np.all(np.diff(distances) >= 0)
    expected = np.sort(np.linalg.norm(obstacles.centres - pose[:2], axis=1))[:3]
    np.testing.assert_allclose(distances, expected)
    far = Obstacles(np.array([[10.0, 0.0]]), np.array([0.1])).sensed(np.zeros(3), 2, 2.0)
    np.testing.assert_array_equal(far, [[2.0, 0.0, 0.0], [2.0, 0.0, 0.0]])


def test_an_obstacle_on_the_path_stops_the_path_following_controller():
    env = PathFollowingEnv(observation="rich", n_obstacles=1, obstacle_offset=0.0, obstacle_radius=(0.15, 0.2))
    assert env.observation_space.shape == (2 * 3 + 2 * 3 + 4,)  # 3 points, 2 sensed obstacles, 4 scalars
    trace, infos = rollout(env, FeedbackLinearizedPIDController.for_env(env), 0)
    assert infos[-1]["collision"] and not infos[-1]["is_success"]
    clearance = env.obstacles.clearance(trace[-1], env.robot_radius)
    assert clearance.min() < 0
    assert all(not info["collision"] for info in infos[:-1])


def test_warmup_episodes_have_no_obstacles():
    env = PathFollowingEnv(n_obstacles=3, warmup_episodes=1)
    env.reset(seed=0)
    assert len(env.obstacles.radii) == 0
    env.reset()
    assert len(env.obstacles.radii) == 3


# -- rewards ---------------------------------------------------------------------------------------------------------


def test_the_guidance_field_runs_along_the_path_and_turns_towards_it():
    np.testing.assert_allclose(guidance_direction(0.0, 0.0, 2.0), [1.0, 0.0])
    left = guidance_direction(0.0, 1.0, 2.0)  # left of a path heading +x: the field points right-down to it
    assert left[1] < 0 and left[0] > 0
    np.testing.assert_allclose(guidance_direction(0.0, 1e6, 2.0), [0.0, -1.0], atol=1e-6)


def test_vector_field_reward_pays_driving_along_the_field():
    env = PathFollowingEnv(reward="vector_field", start_position_noise=0.0, start_heading_noise=0.0)
    env.reset(seed=0, options={"path": Path.straight(6.0), "pose": (0.0, 0.0, 0.0)})
    _, _, _, _, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert info["reward_direction"] == pytest.approx(1.0)
    env.reset(seed=0, options={"path": Path.straight(6.0), "pose": (0.0, 0.0, math.pi / 2)})
    _, _, _, _, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert abs(info["reward_direction"]) < 0.05  # across the path, on it: the field points along it


def test_tracking_return_is_the_reported_error_and_effort():
    env = PathFollowingPIDEnv(reward="tracking", tracking_scale=0.01, angular_weight=0.1)
    obs, _ = env.reset(seed=1)
    policy, total, infos, done = FixedGainsPolicy.for_env(env), 0.0, [], False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.predict(obs)[0])
        total += reward
        infos.append(info)
        done = terminated or truncated
    assert infos[-1]["is_success"]
    expected = -sum(i["cross_track_error"] for i in infos) / 0.01 - 0.1 * sum(i["effort"] for i in infos)
    assert total == pytest.approx(expected)


def test_leaving_the_bound_under_tracking_costs_more_than_staying():
    env = PathFollowingEnv(reward="tracking", action_mode="residual", max_deviation=0.3)
    # 0.29 m left of a straight path, facing away from it: the first step leaves the bound
    env.reset(seed=0, options={"path": Path.straight(6.0), "pose": (1.0, 0.29, math.pi / 2)})
    _, reward, terminated, _, info = env.step(np.array([1.0, 1.0], dtype=np.float32))
    assert terminated and not info["is_success"] and info["cross_track_error"] > 0.3
    steps_left = env._max_steps - 1
    staying = -0.3 / 0.01 * (1 + steps_left)  # at the bound until the time limit
    assert reward == pytest.approx(staying - env.weights.failure - info["penalty_angular"])


# -- checkers --------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("cls", "keywords"),
    [
        (PathFollowingEnv, {"action_mode": "residual", "observation": "full", "reward": "tracking"}),
        (PathFollowingEnv, {"action_mode": "residual", "base_controller": "pure_pursuit", "reward": "vector_field"}),
        (PathFollowingEnv, {"n_obstacles": 3, "disturbances": "realistic"}),
        (PathFollowingPIDEnv, {"action_mode": "residual", "observation": "full", "disturbances": "realistic"}),
        (PathFollowingPIDEnv, {"n_obstacles": 2, "observation": "rich", "reward": "tracking"}),
    ],
)
@CHECKER_WARNINGS_FAIL
def test_options_pass_gymnasiums_and_sb3s_env_checkers(cls, keywords):
    gym_check_env(cls(**keywords), skip_render_check=True)
    sb3_check_env(cls(**keywords), warn=False)
    frame = cls(render_mode="rgb_array", render_size=64, **keywords)
    frame.reset(seed=0)
    assert frame.render().shape == (64, 64, 3)


def test_options_reach_the_registered_ids_through_gym_make():
    env = gym.make("PathFollowingPID-v0", action_mode="residual", disturbances="realistic", observation="full")
    assert isinstance(env.unwrapped.gain_map, ResidualGains)
    assert env.unwrapped.disturbances == DISTURBANCE_PRESETS["realistic"]


# -- the MuJoCo robot ------------------------------------------------------------------------------------------------


def test_the_mujoco_robot_drives_close_to_the_unicycle_but_not_exactly():
    robot = MujocoDifferentialDrive()
    robot.reset(np.array([1.0, 2.0, 0.5]))
    np.testing.assert_allclose(robot.pose(), [1.0, 2.0, 0.5], atol=1e-9)
    for _ in range(30):  # 3 s straight at 0.4 m/s
        pose = robot.step(0.4, 0.0, 0.1)
    travelled = np.hypot(pose[0] - 1.0, pose[1] - 2.0)
    assert 0.4 * 3 * 0.9 < travelled < 0.4 * 3  # it accelerates from rest: a little short of u·t
    assert pose[2] == pytest.approx(0.5, abs=0.01)
    speed, turn = robot.body_velocity()
    assert speed == pytest.approx(0.4, rel=0.05) and abs(turn) < 0.01
    robot.reset(np.zeros(3))
    for _ in range(20):
        robot.step(0.2, 1.0, 0.1)
    assert robot.body_velocity()[1] == pytest.approx(1.0, rel=0.1)
    assert WHEEL_BASE == 0.3


@CHECKER_WARNINGS_FAIL
def test_pathfollowing_mujoco_passes_the_checkers_and_its_controllers_complete_paths():
    env = gym.make("PathFollowingMujoco-v0", observation="rich")
    assert env.unwrapped.robot == "mujoco" and env.unwrapped.tuned_gains == MUJOCO_TUNED_GAINS
    gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(PathFollowingEnv(robot="mujoco"), warn=False)
    for controller in (FeedbackLinearizedPIDController.for_env(env), PurePursuitController.for_env(env)):
        results = [run_episode(controller, env, seed=seed) for seed in range(3)]
        assert all(r.success for r in results)
        assert max(r.mean_cross_track for r in results) < 0.05
    _, infos = rollout(env, FeedbackLinearizedPIDController.for_env(env), 0)
    assert any(abs(i["true_speed"] - i["speed"]) > 1e-3 for i in infos)  # the physics lags the command
    frame = PathFollowingEnv(robot="mujoco", render_mode="rgb_array", render_size=48)
    frame.reset(seed=0)
    assert frame.render().shape == (48, 48, 3)


def test_residual_modes_and_fixed_gains_use_the_gains_tuned_for_the_robot():
    pid = PathFollowingPIDEnv(robot="mujoco", action_mode="residual")
    assert pid.gain_map.nominal == MUJOCO_TUNED_GAINS
    assert FixedGainsPolicy.for_env(pid).action.tolist() == [0.0, 0.0, 0.0, 0.0]
    other = PIDGains(kp=3.0, ki=0.3, kd=0.1, epsilon=0.1)
    assert FixedGainsPolicy.for_env(pid, gains=other).action[0] == pytest.approx(math.log(3.0 / MUJOCO_TUNED_GAINS.kp, 2))
    assert PathFollowingEnv(robot="mujoco", action_mode="residual")._base.gains == MUJOCO_TUNED_GAINS
    assert PathFollowingEnv(action_mode="residual")._base.gains == HAND_TUNED_GAINS


def test_robot_must_be_known():
    with pytest.raises(ValueError, match="robot must be one of"):
        PathFollowingEnv(robot="gazebo")
