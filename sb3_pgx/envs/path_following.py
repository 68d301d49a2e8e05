"""Path following with a unicycle robot: ``PathFollowing-v0`` (learn velocities) and ``PathFollowingPID-v0``
(learn the coefficients of a feedback-linearised PID controller).

Episode. Each reset draws a random smooth path (:func:`~sb3_pgx.envs.paths.random_path`) from the env's seeded
RNG and puts the robot near its start, roughly facing along it. The environment tracks the robot's progress t
along the path: every step, t moves to the closest path point within a short window ahead of the current t (it
never decreases, and the window keeps a path that comes back near itself from being short-cut). The distance to
that point is the cross-track error. The point to follow is the path point ``lookahead`` metres of arc length
ahead of the progress point (the path's end once that is closer).

The episode terminates with success when the robot is within ``goal_radius`` of the end of the path or its
progress reaches the end, with failure when the cross-track error exceeds ``max_deviation``, and is truncated at
``time_limit``. ``info`` holds ``cross_track_error`` (m), ``progress`` (t in [0, 1]), ``is_success``, ``time``
(s), the applied ``speed``/``turn_rate`` and the reward terms (see :mod:`sb3_pgx.envs.rewards`).

Observations (float32, metres and radians, robot frame: x ahead of the robot, y to its left):

* ``observation="target"`` (default, as in Micko, Lee and Suen's path-following talk): ``(x_r, y_r)`` of the point to follow;
* ``observation="rich"``: ``n_lookahead`` points spaced ``lookahead`` apart along the path (the first is the
  point to follow), then the heading error θ − θ_path ∈ [-π, π), the signed cross-track offset (> 0: robot left
  of the path), and the speed and turn rate applied at the previous step. The classical controllers of
  :mod:`sb3_pgx.envs.controllers` read this observation: first two entries for pure pursuit, last four for the PID.

* ``observation="full"``: the rich observation with, between the points and the four scalars, the path's
  curvature (1/m) at each look-ahead point and the rate of the signed offset (m/s, 0 at the first step): what a
  gain schedule needs to tell a bend ahead from a straight, and a growing error from a shrinking one. Curvatures are
  clipped to ±max(max_curvature, 1) (1/m) and the offset rate to ±2·max_speed (large sensor noise reaches it).

With obstacles (``n_obstacles > 0``, see :mod:`sb3_pgx.envs.obstacles`) every observation adds, before the four
scalars of the rich and full ones, ``n_observed_obstacles`` rows (x_r, y_r, radius) of the nearest obstacles in the
robot frame; touching one ends the episode as a failure (``info["collision"]``).

Actions: ``action_mode="absolute"`` (default) is the action described in each class. ``action_mode="residual"``
on ``PathFollowing-v0`` is residual RL (Johannink et al., "Residual reinforcement learning for robot control",
ICRA 2019; Silver et al., "Residual policy learning", 2018): a classical controller (``base_controller``: the
feedback-linearised PID with the hand-tuned gains, or pure pursuit, see :mod:`sb3_pgx.envs.controllers`) computes
its normalised command from the rich observation, and the agent's action, scaled by ``residual_scale``, is added to
it before clipping to [-1, 1]: action 0 drives exactly as the controller does. On ``PathFollowingPID-v0`` it selects
the gains as residuals around the hand-tuned ones (:class:`~sb3_pgx.envs.pid.ResidualGains`).

Disturbances (``disturbances="realistic"``, a dict or :class:`~sb3_pgx.envs.disturbances.Disturbances`; ``None``
by default): sensor noise on the pose the observation and the controllers see, and a drive train with lag,
saturation, bounded acceleration, slip and mismatched wheel parameters between the command and the motion (see
:mod:`sb3_pgx.envs.disturbances`). Cross-track error, success, collisions and the reward's error terms use the true
pose; the shaped reward's direction term uses the target the agent was shown (from the measured pose).

Robots: ``robot="kinematic"`` (default) integrates the unicycle model; ``robot="mujoco"`` drives a simulated
differential-drive robot with wheels, inertia and friction (:mod:`sb3_pgx.envs.mujoco_robot`; registered as
``PathFollowingMujoco-v0``), through the same observation, action and ``info``. With disturbances, the drive train
filters the command before it reaches the wheels. ``info`` holds the realised ``true_speed`` and
``true_turn_rate`` besides the commanded ``speed`` and ``turn_rate`` whenever they can differ.

Random draws for disturbances and obstacles come from a generator seeded from the reset seed, apart from the path
draws: a seed gives the same path whatever the options.

Warm-up curriculum (Micko, Lee and Suen's "head towards a goal before path following"): the first ``warmup_episodes`` resets
of an instance are goal-reaching episodes: the path is a straight segment of ``warmup_goal_distance`` m, the robot
starts on it with a uniformly random heading, the point to follow is the segment's end (the goal), and success
needs the robot within ``goal_radius`` of it. Everything else is as in path episodes. ``reset(options=...)``
accepts ``{"warmup": True}`` to force such an episode, ``{"path": Path}`` to follow a given path and
``{"pose": (x, y, θ)}`` to start from a given pose (m, m, rad) instead of a random one near the path start (the
start-pose draws are made either way; a given path skips the path draw). Warm-up episodes have no obstacles.
"""

from __future__ import annotations

import math
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sb3_pgx.common.checks import (
    check_between,
    check_choice,
    check_int,
    check_non_negative,
    check_positive,
    check_range,
)
from sb3_pgx.envs.disturbances import Disturbances, DriveTrain, make_disturbances
from sb3_pgx.envs.kinematics import INTEGRATORS, UnicycleLimits, to_robot_frame, unicycle_step, wrap_angle
from sb3_pgx.envs.obstacles import Obstacles
from sb3_pgx.envs.paths import Path, Projection, random_path
from sb3_pgx.envs.pid import (
    TUNED_GAINS,
    GainRanges,
    PIDGains,
    ResidualGains,
    feedback_linearization,
    pid_output,
    point_velocity,
)
from sb3_pgx.envs.rewards import (
    RewardTerms,
    RewardWeights,
    guidance_direction,
    reward_terms,
    tracking_terms,
    vector_field_terms,
)

OBSERVATIONS = ("target", "rich", "full")
#: number of scalars after the points in the rich observation: heading error, offset, speed, turn rate
RICH_SCALARS = 4
REWARDS = ("shaped", "tracking", "vector_field")
ACTION_MODES = ("absolute", "residual")
ROBOTS = ("kinematic", "mujoco")
BASE_CONTROLLERS = ("pid", "pure_pursuit")

Observation = NDArray[np.float32]


class PathFollowingEnv(gym.Env[np.ndarray, np.ndarray]):
    """A unicycle robot following random smooth paths; the action is ``(u, ω)`` scaled to [-1, 1].

    Action ``(a_u, a_ω) ∈ [-1, 1]²`` maps affinely to u ∈ [min_speed, max_speed] and ω ∈ [-max_turn_rate,
    max_turn_rate] (see :class:`~sb3_pgx.envs.kinematics.UnicycleLimits`) and is held for ``dt`` seconds.

    :param max_speed: highest forward speed u_max in m/s, > 0
    :param max_turn_rate: highest turn rate ω_max in rad/s, > 0
    :param min_speed: lowest forward speed in m/s, in [-max_speed, max_speed) (default 0: no reversing)
    :param dt: time step in s, > 0
    :param integrator: ``"exact"`` (closed-form arc) or ``"rk4"`` (one Runge-Kutta step per time step)
    :param robot: ``"kinematic"`` (the unicycle model) or ``"mujoco"`` (a physics robot with wheels, inertia and
        friction, :mod:`sb3_pgx.envs.mujoco_robot`; ``integrator`` is then unused)
    :param path_length: arc length of the random paths in m, > 0
    :param max_curvature: bound on the paths' absolute curvature in 1/m, ≥ 0 (0: straight paths)
    :param n_curvature_modes: number of sinusoids in a path's curvature profile, ≥ 1
    :param lookahead: arc length in m between the progress point and the point to follow, > 0
    :param observation: ``"target"``, ``"rich"`` or ``"full"`` (see the module docstring)
    :param n_lookahead: number of look-ahead points of the rich observation, ≥ 1
    :param max_deviation: distance bound e_max in m: a larger cross-track error ends the episode (failure), > 0
    :param goal_radius: distance in m from the path's end that counts as arrived, > 0
    :param time_limit: episode time limit in s (> 0); ``None``: 2·path_length/max_speed + 10 s
    :param start_position_noise: the robot starts uniformly within this distance (m) of the path start,
        in [0, max_deviation)
    :param start_heading_noise: the robot's initial heading is the path's ± up to this angle (rad), in [0, π]
    :param direction_weight: w_dir of the direction reward, ≥ 0
    :param distance_weight: w_dist of the distance reward, ≥ 0
    :param angular_weight: w_ang of the angular-velocity penalty, ≥ 0
    :param success_reward: bonus on reaching the end, ≥ 0; the default 50 = w_dir/(1 − γ) for γ = 0.98 (see
        :mod:`sb3_pgx.envs.rewards`)
    :param failure_penalty: penalty on leaving the bound or colliding, ≥ 0
    :param reward: ``"shaped"`` (the talk's), ``"tracking"`` (the reported metric as a cost; needs a controller
        that drives: ``action_mode="residual"`` or ``PathFollowingPID-v0``) or ``"vector_field"`` (see
        :mod:`sb3_pgx.envs.rewards`)
    :param tracking_scale: the cross-track error in m that costs 1 per step under ``reward="tracking"``, > 0
    :param vector_field_gain: k in 1/m of the guidance field of ``reward="vector_field"``, > 0
    :param action_mode: ``"absolute"`` or ``"residual"`` (see the module docstring)
    :param base_controller: the controller a residual action corrects, ``"pid"`` or ``"pure_pursuit"``
    :param residual_scale: the largest residual, as a fraction of the normalised action range, in (0, 1]
    :param disturbances: ``None``, ``"realistic"``, a dict of :class:`~sb3_pgx.envs.disturbances.Disturbances`
        fields (optionally with ``"preset"``) or a ``Disturbances``
    :param n_obstacles: number of obstacles per path episode, ≥ 0
    :param obstacle_radius: (low, high) of the obstacles' radii in m, 0 < low < high
    :param obstacle_offset: largest lateral offset of an obstacle's centre from the path in m, ≥ 0
    :param n_observed_obstacles: number of nearest obstacles in the observation (when ``n_obstacles > 0``), ≥ 1
    :param obstacle_range: range of the obstacle sensor in m, > 0
    :param robot_radius: the robot's radius for collisions in m, > 0
    :param warmup_episodes: number of goal-reaching episodes before path following starts, ≥ 0
    :param warmup_goal_distance: distance to the goal in warm-up episodes, in m, > 0
    :param render_mode: ``None``, ``"rgb_array"`` or ``"human"``
    :param render_size: width and height of rendered frames in pixels, ≥ 16
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        *,
        max_speed: float = 0.5,
        max_turn_rate: float = 1.5,
        min_speed: float = 0.0,
        dt: float = 0.1,
        integrator: str = "exact",
        robot: str = "kinematic",
        path_length: float = 6.0,
        max_curvature: float = 1.0,
        n_curvature_modes: int = 3,
        lookahead: float = 0.5,
        observation: str = "target",
        n_lookahead: int = 3,
        max_deviation: float = 1.0,
        goal_radius: float = 0.2,
        time_limit: float | None = None,
        start_position_noise: float = 0.1,
        start_heading_noise: float = math.pi / 4,
        direction_weight: float = 1.0,
        distance_weight: float = 0.5,
        angular_weight: float = 0.1,
        success_reward: float = 50.0,
        failure_penalty: float = 10.0,
        reward: str = "shaped",
        tracking_scale: float = 0.01,
        vector_field_gain: float = 2.0,
        action_mode: str = "absolute",
        base_controller: str = "pid",
        residual_scale: float = 0.25,
        disturbances: str | dict[str, Any] | Disturbances | None = None,
        n_obstacles: int = 0,
        obstacle_radius: tuple[float, float] = (0.1, 0.2),
        obstacle_offset: float = 0.3,
        n_observed_obstacles: int = 2,
        obstacle_range: float = 2.0,
        robot_radius: float = 0.1,
        warmup_episodes: int = 0,
        warmup_goal_distance: float = 2.0,
        render_mode: str | None = None,
        render_size: int = 400,
    ) -> None:
        super().__init__()
        self.limits = UnicycleLimits(max_speed=max_speed, max_turn_rate=max_turn_rate, min_speed=min_speed)
        self.dt = check_positive("dt", dt)
        self.integrator = check_choice("integrator", integrator, INTEGRATORS)
        self.robot = check_choice("robot", robot, ROBOTS)
        self._robot: Any = None
        if self.robot == "mujoco":
            from sb3_pgx.envs.mujoco_robot import MujocoDifferentialDrive, substeps  # only when asked for: needs mujoco

            self._robot = MujocoDifferentialDrive()
            substeps(self.dt, self._robot.timestep)  # dt must be whole MuJoCo steps
        self.path_length = check_positive("path_length", path_length)
        self.max_curvature = check_non_negative("max_curvature", max_curvature)
        self.n_curvature_modes = check_int("n_curvature_modes", n_curvature_modes, 1)
        self.lookahead = check_positive("lookahead", lookahead)
        self.observation = check_choice("observation", observation, OBSERVATIONS)
        self.n_lookahead = check_int("n_lookahead", n_lookahead, 1) if observation != "target" else 1
        self.max_deviation = check_positive("max_deviation", max_deviation)
        self.goal_radius = check_positive("goal_radius", goal_radius)
        self.time_limit = None if time_limit is None else check_positive("time_limit", time_limit)
        self.start_position_noise = check_non_negative("start_position_noise", start_position_noise)
        if self.start_position_noise >= self.max_deviation:
            raise ValueError(
                f"start_position_noise must be in [0, max_deviation={self.max_deviation}), got {start_position_noise!r}"
            )
        self.start_heading_noise = check_between("start_heading_noise", start_heading_noise, 0.0, math.pi)
        self.weights = RewardWeights(direction_weight, distance_weight, angular_weight, success_reward, failure_penalty)
        self.reward = check_choice("reward", reward, REWARDS)
        self.tracking_scale = check_positive("tracking_scale", tracking_scale)
        self.vector_field_gain = check_positive("vector_field_gain", vector_field_gain)
        self.action_mode = check_choice("action_mode", action_mode, ACTION_MODES)
        self.base_controller = check_choice("base_controller", base_controller, BASE_CONTROLLERS)
        self.residual_scale = check_between("residual_scale", residual_scale, 0.0, 1.0, open_low=True)
        if self.reward == "tracking" and not self._controller_drives():
            raise ValueError(
                "reward='tracking' pays nothing for progress, so it needs a controller that drives:"
                " use action_mode='residual' on PathFollowing-v0, or PathFollowingPID-v0"
            )
        self.disturbances = make_disturbances(disturbances)
        self._drive: DriveTrain | None = None
        if self.disturbances is not None and self.disturbances.affects_drive:
            self._drive = DriveTrain(self.disturbances, self.limits.max_speed, self.dt)
        self.n_obstacles = check_int("n_obstacles", n_obstacles, 0)
        self.obstacle_radius = check_range("obstacle_radius", obstacle_radius, 0.0, open_minimum=True)
        self.obstacle_offset = check_non_negative("obstacle_offset", obstacle_offset)
        self.n_observed_obstacles = check_int("n_observed_obstacles", n_observed_obstacles, 1) if self.n_obstacles else 0
        self.obstacle_range = check_positive("obstacle_range", obstacle_range)
        self.robot_radius = check_positive("robot_radius", robot_radius)
        self.warmup_episodes = check_int("warmup_episodes", warmup_episodes, 0)
        self.warmup_goal_distance = check_positive("warmup_goal_distance", warmup_goal_distance)
        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        self.render_size = check_int("render_size", render_size, 16)
        self.metadata = {**self.metadata, "render_fps": 1.0 / self.dt}

        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._observation_box = self._make_observation_space()
        self.observation_space = self._observation_box
        # how far (m of arc length) progress may advance in one step
        self._window = self.max_deviation + abs(self.limits.max_speed) * self.dt

        self._episodes = 0
        self._path = Path.straight(1.0)
        self._pose = np.zeros(3)
        self._progress = Projection(0.0, np.zeros(2), 0.0, 0.0, 0.0)
        # what the sensors report: the pose with noise, and its projection on the path
        self._measured_pose = np.zeros(3)
        self._measured = self._progress
        self._offset_rate = 0.0
        self._command_applied = (0.0, 0.0)
        self._realised = (0.0, 0.0)
        self._obstacles = Obstacles.none()
        self._collision = False
        self._extras_rng = np.random.default_rng()
        self._base = self._make_base_controller()
        self._base_state: Any = None
        self._time = 0.0
        self._steps = 0
        self._max_steps = 1
        self._goal_mode = False
        self._trace: list[NDArray[np.float64]] = []
        self._renderer: Any = None
        self._viewer: Any = None

    # -- spaces -----------------------------------------------------------------------------------------------------

    def _make_observation_space(self) -> spaces.Box:
        step = max(abs(self.limits.max_speed), abs(self.limits.min_speed)) * self.dt
        reach = self.max_deviation + max(self.n_lookahead * self.lookahead, self.warmup_goal_distance) + step
        low = [np.full(2 * self.n_lookahead, -reach)]
        high = [np.full(2 * self.n_lookahead, reach)]
        if self.observation == "full":
            curvature = max(self.max_curvature, 1.0)
            rate = 2 * self.limits.max_speed
            low.append(np.concatenate([np.full(self.n_lookahead, -curvature), [-rate]]))
            high.append(np.concatenate([np.full(self.n_lookahead, curvature), [rate]]))
        if self.n_obstacles:
            r = self.obstacle_range
            low.append(np.tile([-r, -r, 0.0], self.n_observed_obstacles))
            high.append(np.tile([r, r, self.obstacle_radius[1]], self.n_observed_obstacles))
        if self.observation != "target":
            offset = self.max_deviation + step
            low.append(np.array([-np.pi, -offset, self.limits.min_speed, -self.limits.max_turn_rate]))
            high.append(np.array([np.pi, offset, self.limits.max_speed, self.limits.max_turn_rate]))
        return spaces.Box(np.concatenate(low).astype(np.float32), np.concatenate(high).astype(np.float32), dtype=np.float32)

    def _controller_drives(self) -> bool:
        """Whether a controller, not the agent, moves the robot along the path (the agent only corrects it)."""
        return self.action_mode == "residual"

    def _make_base_controller(self) -> Any:
        """The classical controller a residual action corrects (``None`` in absolute mode)."""
        if self.action_mode != "residual":
            return None
        # imported here: the controllers read this module's observation layout
        from sb3_pgx.envs.controllers import FeedbackLinearizedPIDController, PurePursuitController

        if self.base_controller == "pid":
            return FeedbackLinearizedPIDController(self.limits, self.dt, self.tuned_gains)
        return PurePursuitController(self.limits)

    # -- public state -------------------------------------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The path of the current episode."""
        return self._path

    @property
    def pose(self) -> NDArray[np.float64]:
        """The robot pose ``(x, y, θ)`` in m, m, rad (a copy)."""
        return self._pose.copy()

    @property
    def trajectory(self) -> NDArray[np.float64]:
        """Positions ``(n, 2)`` in m the robot has occupied this episode, the start included."""
        return np.array(self._trace)

    @property
    def cross_track_error(self) -> float:
        """Current distance from the robot to the path, in m."""
        return self._progress.distance

    @property
    def progress(self) -> float:
        """Current progress t ∈ [0, 1] along the path."""
        return self._progress.t

    @property
    def tuned_gains(self) -> PIDGains:
        """The PID gains tuned for this env's robot (the classical controllers' and residual modes' default)."""
        return TUNED_GAINS[self.robot]

    @property
    def obstacles(self) -> Obstacles:
        """The obstacles of the current episode (none in warm-up episodes)."""
        return self._obstacles

    # -- episode ----------------------------------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Observation, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._extras_rng = np.random.default_rng([seed, 1])
        options = options or {}
        self._goal_mode = bool(options.get("warmup", self._episodes < self.warmup_episodes))
        self._episodes += 1
        rng = self.np_random
        if "path" in options:
            if not isinstance(options["path"], Path):
                raise ValueError(f"options['path'] must be a sb3_pgx.envs.Path, got {type(options['path']).__name__}")
            self._path = options["path"]
        elif self._goal_mode:
            self._path = Path.straight(self.warmup_goal_distance, heading=rng.uniform(-np.pi, np.pi))
        else:
            self._path = random_path(rng, self.path_length, self.max_curvature, self.n_curvature_modes)
        radius = self.start_position_noise * math.sqrt(rng.uniform())
        angle = rng.uniform(-np.pi, np.pi)
        heading_noise = rng.uniform(-np.pi, np.pi) if self._goal_mode else rng.uniform(-1, 1) * self.start_heading_noise
        start = self._path.position(0.0) + radius * np.array([math.cos(angle), math.sin(angle)])
        heading = float(wrap_angle(float(self._path.heading(0.0)) + heading_noise))
        self._pose = np.array([start[0], start[1], heading])
        if "pose" in options:
            x, y, theta = np.asarray(options["pose"], dtype=np.float64).reshape(3)
            self._pose = np.array([x, y, float(wrap_angle(theta))])
            start = self._pose[:2].copy()
        self._progress = self._path.project(start, 0.0, min(1.0, self._window / self._path.length))
        self._obstacles = Obstacles.none()
        if self.n_obstacles and not self._goal_mode:
            self._obstacles = Obstacles.along(
                self._extras_rng, self._path, self.n_obstacles, self.obstacle_radius, self.obstacle_offset
            )
        self._collision = False
        if self._drive is not None:
            self._drive.reset(self._extras_rng)
        if self._robot is not None:
            self._robot.reset(self._pose)
        self._sense(first=True)
        self._command_applied = (0.0, 0.0)
        self._realised = (0.0, 0.0)
        self._time, self._steps = 0.0, 0
        limit = self.time_limit if self.time_limit is not None else 2 * self._path.length / self.limits.max_speed + 10
        self._max_steps = max(1, math.ceil(limit / self.dt - 1e-9))
        self._trace = [start.copy()]
        self._reset_controller()
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(False)

    def step(self, action: NDArray[np.float32]) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        shown_target = self._targets_robot_frame()[0]
        before = self._progress
        speed, turn_rate = self._command(np.asarray(action, dtype=np.float64))
        self._command_applied = (speed, turn_rate)
        start = self._pose[:2].copy()
        self._move((speed, turn_rate) if self._drive is None else self._drive.apply(speed, turn_rate))
        self._time += self.dt
        self._steps += 1
        self._trace.append(self._pose[:2].copy())
        t = self._progress.t
        self._progress = self._path.project(self._pose[:2], t, min(1.0, t + self._window / self._path.length))
        self._sense(first=False)

        self._collision = self._obstacles.collides(self._pose[:2], self.robot_radius)
        failure = self._progress.distance > self.max_deviation or self._collision
        near_goal = float(np.linalg.norm(self._pose[:2] - self._path.position(1.0))) <= self.goal_radius
        success = not failure and (near_goal or (not self._goal_mode and self._progress.t >= 1.0))
        terminated = success or failure
        truncated = not terminated and self._steps >= self._max_steps
        terms = self._reward_terms(shown_target, before, self._pose[:2] - start, success, failure)
        if self.render_mode == "human":
            self.render()
        return self._observation(), terms.total, terminated, truncated, self._info(success, terms)

    def _move(self, command: tuple[float, float]) -> None:
        """Drive the robot with ``command`` (u, ω) for one step; set the pose and the realised (u, ω)."""
        if self._robot is None:
            self._pose = unicycle_step(self._pose, *command, self.dt, self.integrator)
            self._realised = command
        else:
            self._pose = self._robot.step(*command, self.dt)
            self._realised = self._robot.body_velocity()

    def _reward_terms(
        self,
        shown_target: NDArray[np.float64],
        before: Projection,
        displacement: NDArray[np.float64],
        success: bool,
        failure: bool,
    ) -> RewardTerms:
        """This step's reward (``self.reward``), from the true motion and the commanded turn rate."""
        speed, turn_rate = self._realised[0], self._command_applied[1]
        bounds = dict(max_turn_rate=self.limits.max_turn_rate, max_deviation=self.max_deviation)
        if self.reward == "tracking":
            steps_left = self._max_steps - self._steps
            return tracking_terms(
                self.weights,
                turn_rate,
                self._progress.distance,
                tracking_scale=self.tracking_scale,
                steps_left=steps_left,
                failure=failure,
                **bounds,
            )
        if self.reward == "vector_field":
            field = guidance_direction(before.heading, before.offset, self.vector_field_gain)
            return vector_field_terms(
                self.weights,
                field,
                displacement,
                turn_rate,
                self._progress.distance,
                max_speed=self.limits.max_speed,
                dt=self.dt,
                success=success,
                failure=failure,
                **bounds,
            )
        return reward_terms(
            self.weights,
            shown_target,
            speed,
            turn_rate,
            self._progress.distance,
            max_speed=self.limits.max_speed,
            success=success,
            failure=failure,
            **bounds,
        )

    def _sense(self, first: bool) -> None:
        """Update what the sensors report after the pose changed: the measured pose, its projection, ė."""
        previous_offset = self._measured.offset
        if self.disturbances is None or not self.disturbances.senses_noise:
            self._measured_pose, self._measured = self._pose, self._progress
        else:
            d = self.disturbances
            noise = self._extras_rng.normal(0.0, [d.position_noise, d.position_noise, d.heading_noise])
            self._measured_pose = self._pose + noise
            self._measured_pose[2] = float(wrap_angle(self._measured_pose[2]))
            t = self._progress.t
            low, high = max(0.0, t - self._window / self._path.length), min(1.0, t + self._window / self._path.length)
            self._measured = self._path.project(self._measured_pose[:2], low, high)
        self._offset_rate = 0.0 if first else (self._measured.offset - previous_offset) / self.dt

    # -- hooks for subclasses -----------------------------------------------------------------------------------------

    def _command(self, action: NDArray[np.float64]) -> tuple[float, float]:
        """``(u, ω)`` in m/s and rad/s to apply for this step's action."""
        if self._base is None:
            return self.limits.command_from_action(action)
        base, self._base_state = self._base.act(self._controller_observation()[None], self._base_state, None)
        residual = self.residual_scale * np.clip(action, -1.0, 1.0)
        return self.limits.command_from_action(np.clip(base[0] + residual, -1.0, 1.0))

    def _reset_controller(self) -> None:
        """Reset any controller state at the start of an episode."""
        self._base_state = None

    def _extra_info(self) -> dict[str, Any]:
        return {}

    def _holonomic_point(self) -> NDArray[np.float64] | None:
        return None

    # -- observation and info -----------------------------------------------------------------------------------------

    def _targets_t(self) -> NDArray[np.float64]:
        """Path parameters t of the points to follow."""
        if self._goal_mode:
            return np.ones(self.n_lookahead)
        ahead = self._progress.t + np.arange(1, self.n_lookahead + 1) * self.lookahead / self._path.length
        return np.minimum(ahead, 1.0)

    def _targets_world(self) -> NDArray[np.float64]:
        return np.atleast_2d(self._path.position(self._targets_t()))

    def _targets_robot_frame(self) -> NDArray[np.float64]:
        return to_robot_frame(self._targets_world(), self._measured_pose)

    def _rich_scalars(self) -> NDArray[np.float64]:
        heading_error = float(wrap_angle(self._measured_pose[2] - self._measured.heading))
        return np.array([heading_error, self._measured.offset, *self._command_applied])

    def _controller_observation(self) -> NDArray[np.float64]:
        """The rich observation's layout (points, then the four scalars) that the classical controllers read."""
        return np.concatenate([self._targets_robot_frame().reshape(-1), self._rich_scalars()])

    def _observation(self) -> Observation:
        parts = [self._targets_robot_frame().reshape(-1)]
        if self.observation == "full":
            curvature = self._path.curvature(self._targets_t())
            parts.append(np.concatenate([np.atleast_1d(curvature), [self._offset_rate]]))
        if self.n_obstacles:
            parts.append(self._obstacles.sensed(self._measured_pose, self.n_observed_obstacles, self.obstacle_range).ravel())
        if self.observation != "target":
            parts.append(self._rich_scalars())
        obs = np.concatenate(parts).astype(np.float32)
        return np.clip(obs, self._observation_box.low, self._observation_box.high)

    def _info(self, success: bool, terms: RewardTerms | None = None) -> dict[str, Any]:
        info: dict[str, Any] = {
            "cross_track_error": self._progress.distance,
            "progress": self._progress.t,
            "is_success": success,
            "time": self._time,
            "speed": self._command_applied[0],
            "turn_rate": self._command_applied[1],
            "warmup": self._goal_mode,
            "effort": min((self._command_applied[1] / self.limits.max_turn_rate) ** 2, 1.0),
        }
        if self.disturbances is not None or self._robot is not None:
            info.update(true_speed=self._realised[0], true_turn_rate=self._realised[1])
        if self.n_obstacles:
            info["collision"] = self._collision
        if terms is not None:
            info.update(
                reward_direction=terms.direction,
                reward_distance=terms.distance,
                penalty_angular=terms.angular,
                reward_terminal=terms.terminal,
            )
        info.update(self._extra_info())
        return info

    # -- rendering ----------------------------------------------------------------------------------------------------

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame ``(render_size, render_size, 3)`` for ``"rgb_array"``; shows it for ``"human"``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        from sb3_pgx.envs.rendering import HumanViewer, Scene, SceneRenderer

        if self._renderer is None:
            self._renderer = SceneRenderer(self.render_size)
        caption = f"t={self._time:5.1f}s  e={self._progress.distance:.3f}m  progress={self._progress.t:.2f}"
        scene = Scene(
            path=self._path.points,
            trace=self.trajectory,
            pose=self._pose,
            targets=self._targets_world(),
            holonomic_point=self._holonomic_point(),
            caption=caption,
            obstacles=np.column_stack([self._obstacles.centres, self._obstacles.radii]),
        )
        frame = self._renderer.draw(scene)
        if self.render_mode == "rgb_array":
            return frame
        if self._viewer is None:
            self._viewer = HumanViewer(self.metadata["render_fps"])
        self._viewer.show(frame)
        return None

    def close(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        self._renderer = None


class PathFollowingPIDEnv(PathFollowingEnv):
    """The extension: the agent chooses the coefficients of a feedback-linearised PID path-following controller.

    Action ``a ∈ [-1, 1]^4`` maps affinely to (K_p, K_i, K_d, ε) within the given ranges (see
    :class:`~sb3_pgx.envs.pid.GainRanges`); with ``action_mode="residual"`` it selects
    ``nominal_gains · residual_factor^a`` (:class:`~sb3_pgx.envs.pid.ResidualGains`), so action 0 drives exactly
    with the nominal gains (with the default ones, as :class:`~sb3_pgx.envs.FixedGainsPolicy` does). Each step the
    controller (see :mod:`sb3_pgx.envs.pid`) takes the
    holonomic point p = (x + ε cos θ, y + ε sin θ), its closest path point (searched ahead of the robot's
    progress), the signed error e of p from the path and the path tangent there, computes
    ṗ = v_ref·t̂ − PID(e)·n̂, turns it into (u, ω) by feedback linearisation and clips them to the robot's limits.
    The integral of e is reset at each episode start and bounded by ``integral_limit``; ė is a backward difference
    (0 at the first step). Paths, observations, rewards, termination and ``info`` are those of
    :class:`PathFollowingEnv` (``info`` adds the coefficients used: ``kp``, ``ki``, ``kd``, ``epsilon``).

    :param action_mode: ``"absolute"`` (the ranges below) or ``"residual"`` (around ``nominal_gains``)
    :param nominal_gains: the gains at action 0 with ``action_mode="residual"``, every coefficient > 0; ``None``: the
        gains tuned for the robot (:attr:`tuned_gains`)
    :param residual_factor: with ``action_mode="residual"``, the largest factor by which an action multiplies or
        divides a nominal coefficient, > 1
    :param kp_range: (low, high) of K_p in 1/s, 0 <= low < high
    :param ki_range: (low, high) of K_i in 1/s², 0 <= low < high
    :param kd_range: (low, high) of K_d (dimensionless), 0 <= low < high
    :param epsilon_range: (low, high) of ε in m, 0 < low < high
    :param reference_speed: feed-forward speed v_ref of the holonomic point along the path in m/s, in (0, max_speed];
        ``None``: max_speed
    :param integral_limit: anti-windup bound on ``|∫e dt|`` in m·s, > 0
    :param kwargs: every other keyword of :class:`PathFollowingEnv` (``base_controller`` and ``residual_scale``
        have no effect here)
    """

    def __init__(
        self,
        *,
        action_mode: str = "absolute",
        nominal_gains: PIDGains | None = None,
        residual_factor: float = 2.0,
        kp_range: tuple[float, float] = (0.0, 5.0),
        ki_range: tuple[float, float] = (0.0, 2.0),
        kd_range: tuple[float, float] = (0.0, 1.0),
        epsilon_range: tuple[float, float] = (0.05, 0.5),
        reference_speed: float | None = None,
        integral_limit: float = 0.5,
        **kwargs: Any,
    ) -> None:
        super().__init__(action_mode=action_mode, **kwargs)
        self.gain_ranges = GainRanges(kp=kp_range, ki=ki_range, kd=kd_range, epsilon=epsilon_range)
        nominal = self.tuned_gains if nominal_gains is None else nominal_gains
        if not isinstance(nominal, PIDGains):
            raise TypeError(f"nominal_gains must be a PIDGains or None, got {type(nominal_gains).__name__}")
        #: the map from actions to coefficients: the ranges, or residuals around the nominal gains
        self.gain_map: GainRanges | ResidualGains = (
            ResidualGains(nominal, residual_factor) if action_mode == "residual" else self.gain_ranges
        )
        speed = self.limits.max_speed if reference_speed is None else reference_speed
        self.reference_speed = check_between("reference_speed", speed, 0.0, self.limits.max_speed, open_low=True)
        self.integral_limit = check_positive("integral_limit", integral_limit)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self._integral = 0.0
        self._previous_error = math.nan
        self._gains: PIDGains | None = None

    def _controller_drives(self) -> bool:
        return True  # the PID drives; the agent picks its gains

    def _make_base_controller(self) -> Any:
        return None

    def _reset_controller(self) -> None:
        self._integral = 0.0
        self._previous_error = math.nan
        self._gains = None

    def _command(self, action: NDArray[np.float64]) -> tuple[float, float]:
        gains = self.gain_map.gains_from_action(action)
        self._gains = gains
        x, y, theta = self._measured_pose  # the controller sees what the sensors report
        point = np.array([x + gains.epsilon * math.cos(theta), y + gains.epsilon * math.sin(theta)])
        t = self._progress.t
        reach = (self._window + gains.epsilon) / self._path.length
        reference = self._path.project(point, t, min(1.0, t + reach))
        correction, integral = pid_output(
            gains, reference.offset, self._integral, self._previous_error, self.dt, self.integral_limit
        )
        self._integral, self._previous_error = float(integral), reference.offset
        velocity = point_velocity(reference.heading, self.reference_speed, correction)
        speed, turn_rate = feedback_linearization(velocity, theta, gains.epsilon)
        return self.limits.clip(float(speed), float(turn_rate))

    def _extra_info(self) -> dict[str, Any]:
        if self._gains is None:
            return {}
        return {"kp": self._gains.kp, "ki": self._gains.ki, "kd": self._gains.kd, "epsilon": self._gains.epsilon}

    def _holonomic_point(self) -> NDArray[np.float64] | None:
        if self._gains is None:
            return None
        x, y, theta = self._pose
        return np.array([x + self._gains.epsilon * math.cos(theta), y + self._gains.epsilon * math.sin(theta)])
