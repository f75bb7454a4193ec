"""The differential-drive racecar of the thesis as a gymnasium environment."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from envs.arena import TIME_STEP, Arena
from envs.car_parts import CarPart
from envs.episode import draw_episode, episode_source
from envs.frame import TaskFrame
from envs.layout import OBS_LAYOUT, OBS_SIZE
from envs.lidar import Lidar
from envs.objective import Objective, Situation
from envs.racecar import TOP_SPEED, friction_range
from envs.spaces import action_space, observation_space, validate_action
from envs.world_distribution import EpisodeLayout, WorldDistribution
from envs.worlds import World


class DiffDriveEnv(gym.Env):
    """PyBullet's differential-drive racecar with a 100-ray lidar, in one of the thesis's worlds.

    ## Description
    The car (``racecar/racecar_differential.urdf`` with its differential gear constraints) drives in
    a world: walls, a start pose and a goal rule (see ``envs.worlds``). What it is rewarded for and
    when an episode ends come from an ``Objective`` supplied by a primitive (the forward-to-goal
    primitive brings the thesis's equations 1 to 5). Everything is expressed in the episode's task
    frame: origin at the start position, +y toward the goal.

    Physics runs at 100 Hz (``TIME_STEP`` = 0.01 s); each env step holds the action for
    ``physics_substeps`` physics steps (default 4, so control runs at 25 Hz and a 400-step episode
    lasts 16 s). At full throttle the car drives about 1 m/s, so a goal 4 to 5 m ahead takes about
    130 steps and a moderate 0.5 m/s about 250.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``. Values outside [-1, 1] are clipped; a NaN, an infinity or a wrong
    shape raises ``ValueError``.

    | Index | Action   | Min | Max | Scaled to                                              |
    |-------|----------|-----|-----|--------------------------------------------------------|
    | 0     | throttle | -1  | 1   | wheel target velocity, ±20 rad/s (±1 m/s)              |
    | 1     | steering | -1  | 1   | steering hinge angle, ±0.5 rad, positive turns left    |

    ## Observation Space
    ``Box(414,)`` float32, in the thesis's order (section 4.3). Slices by name: ``OBS_LAYOUT``.

    | Index   | Name (``OBS_LAYOUT`` key) | Meaning                                              | Unit  |
    |---------|---------------------------|------------------------------------------------------|-------|
    | 0-2     | ``position``              | base position (x, y, z), task frame                  | m     |
    | 3-6     | ``orientation``           | base orientation quaternion (x, y, z, w), task frame | -     |
    | 7       | ``goal_distance``         | goal feature: planar distance (signed, ``ArriveObjective``) | m |
    | 8-10    | ``linear_velocity``       | base linear velocity, task frame                     | m/s   |
    | 11-13   | ``angular_velocity``      | base angular velocity, task frame                    | rad/s |
    | 14-113  | ``lidar_hit_fraction``    | per ray, where along [0.25 m, 8 m] it hit; 1.0 = no hit | -  |
    | 114-413 | ``lidar_hit_point``       | per ray (x, y, z) of the hit, task frame; no hit: the ray's end at 8 m | m |

    Ray ``i`` of 100 points at ``-135° + i * 270°/99`` from the car's nose (ray 0 on the right). With
    no goal the car faces +y, so its nose is the task frame's +y axis at the nominal start.

    The rays start 0.25 m out: a wall nearer than that is not seen (every ray through it reads "no
    hit"), so a controller has to stop before it gets there.

    ## Rewards
    From the objective; ``info`` carries every named component (``reward_<name>``).

    ## Starting State
    The world's nominal start plus uniform jitter (``World.start_jitter``, ``World.yaw_jitter``), the
    goal ``World.goal_distance`` metres straight ahead (uniform in its range), the car at rest. All of
    it is drawn from the reset seed only.

    When ``world`` is a ``WorldDistribution`` (``envs.world_distribution``, e.g. ``"varied"``), each
    reset draws a whole ``EpisodeLayout`` from the reset seed instead: corridor width, which walls
    stand and where, the start and the goal (the task frame points from the start to the goal), the
    lidar's noise and dropout and the wheel friction. ``env.layout`` holds the draw.

    ## Episode End
    - Termination: when the objective says so (forward-to-goal: on a collision by default).
    - Truncation: the time limit of the registered id (400 steps), not this class.

    ``info`` also holds ``collided`` (touched a wall during the step), ``goal_reached`` (base within
    ``goal_radius`` of the goal), ``goals_reached`` (count in this episode, for the dynamic goal),
    ``goal`` (task-frame goal x, y), ``goal_distance`` and ``speed`` (planar, m/s), and the objective's
    finish rule: ``finish_error`` and ``settled`` (``envs.Objective``; forward-to-goal: the goal distance
    and at rest).

    ## Arguments

    ```python
    import gymnasium as gym
    import primitives  # registers the DiffDrive/* ids with the forward-to-goal objective
    env = gym.make("DiffDrive/ForwardToGoal-v1", goal_radius=0.5, lidar_noise_std=0.0)
    ```

    | Parameter          | Type           | Default     | Description                                       |
    |--------------------|----------------|-------------|---------------------------------------------------|
    | ``world``          | str, World, .. | "training"  | the arena (``WORLDS``) or a ``WorldDistribution`` |
    | ``objective``      | Objective      | required    | reward, termination and goal feature              |
    | ``goal_radius``    | float          | 0.5         | metres; within it the goal counts as reached      |
    | ``goal_distance``  | float or range | world's     | override of the goal distance ahead (m)           |
    | ``lidar_noise_std``| float          | 0.0         | Gaussian range noise on hits (m), env's own RNG   |
    | ``lidar_dropout``  | float          | 0.0         | probability a ray reports no hit, env's own RNG   |
    | ``wheel_friction`` | float or range | 1.0         | wheel grip x the URDF's; a range: drawn per reset |
    | ``physics_substeps``| int           | 4           | physics steps per env step                        |
    | ``render_mode``    | str or None    | None        | "rgb_array" (TinyRenderer, headless)              |

    ## Version History
    - v1, later additions that leave every v1 trajectory unchanged: maneuver distributions
      (``envs.maneuver``: a goal relative to the start pose, a rolling start), ``info["finish_error"]``
      and ``info["settled"]``, ``info["speed"]``, the
      ``wheel_friction`` argument (drawn after the other reset draws), world distributions and
      ``Situation.clearance_ahead`` (one exact ray along the nose, for objectives; not observed).
    - v1: an episode depends only on its reset seed and actions: v0 let the contact pairs of earlier
      episodes reorder the solver's work, so a used env and a fresh one drifted apart after the first
      step (and a resumed training run from an uninterrupted one). Trajectories differ from v0's.
    - v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1.0 / (4 * TIME_STEP))}

    def __init__(
        self,
        world: str | World | WorldDistribution = "training",
        objective: Objective | None = None,
        *,
        goal_radius: float = 0.5,
        goal_distance: float | tuple[float, float] | None = None,
        lidar_noise_std: float = 0.0,
        lidar_dropout: float = 0.0,
        wheel_friction: float | tuple[float, float] = 1.0,
        physics_substeps: int = 4,
        render_mode: str | None = None,
    ) -> None:
        if objective is None:
            raise TypeError("DiffDriveEnv needs an objective (e.g. primitives' ForwardToGoalObjective)")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not supported; expected None or 'rgb_array'")
        if goal_radius <= 0.0:
            raise ValueError(f"goal_radius must be positive (m), got {goal_radius}")
        if physics_substeps < 1:
            raise ValueError(f"physics_substeps must be >= 1, got {physics_substeps}")
        for name, value in (("goal_radius", goal_radius), ("lidar_noise_std", lidar_noise_std),
                            ("lidar_dropout", lidar_dropout)):
            if not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number, got {value}")
        self._friction_range = friction_range(wheel_friction)
        self.world, self.distribution = episode_source(world, goal_distance)
        self.layout: EpisodeLayout | None = None
        """The episode's drawn layout when ``world`` is a distribution (None for a fixed world)."""
        self.objective = objective
        self.goal_radius = goal_radius
        self.physics_substeps = physics_substeps
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / (physics_substeps * TIME_STEP))}

        self.action_space = action_space()
        self.observation_space = observation_space()

        self.arena = Arena(self.world.walls, movable_walls=self.distribution is not None, goal_radius=goal_radius,
                           side_openings=getattr(self.distribution, "side_openings", False))
        """The physics world: the PyBullet client, the car, the walls and the goal marker."""
        self.car = self.arena.car
        p = self.arena.client
        # bound once: BulletClient's attribute lookup costs more than these calls themselves
        self._step_simulation = p.stepSimulation
        self._base_pose = p.getBasePositionAndOrientation
        self._base_velocity = p.getBaseVelocity
        self.lidar = Lidar(p, self.car.body, self.car.lidar_link, noise_std=lidar_noise_std, dropout=lidar_dropout)
        self._frame = TaskFrame()
        self._goal = np.zeros(2)
        self._target_heading = math.nan
        self._start_goal_distance = 1.0
        self._goals_reached = 0

    # -- gymnasium API ------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``options`` may set ``goal_distance`` (m) for this episode only."""
        super().reset(seed=seed)
        rng = self.np_random
        self.arena.restore()
        start = draw_episode(self.world, self.distribution, self._friction_range, rng, options)
        self.layout = start.layout
        if start.layout is not None:
            self.arena.movable_walls.place(start.layout)
            self.lidar.noise_std, self.lidar.dropout = start.layout.lidar_noise_std, start.layout.lidar_dropout
        self._frame = start.frame
        distance = start.goal_distance
        self.car.set_wheel_friction(start.wheel_friction)
        self.car.place(start.x, start.y, start.yaw, start.start_speed, start.start_yaw_rate)
        self._goals_reached = 0
        self._target_heading = start.target_heading
        self.set_goal(start.task_goal)
        self._start_goal_distance = distance
        obs, info = self._observe(collided=False)
        return obs, info

    def step(self, action):
        """Hold ``action`` for ``physics_substeps`` physics steps and report the outcome."""
        throttle, steering = validate_action(action)
        self.car.apply_action(throttle, steering)
        collided = False
        for _ in range(self.physics_substeps):
            self._step_simulation()
            collided = collided or self.arena.touching_wall()
        obs, info = self._observe(collided, np.array([throttle, steering]))
        s = self._situation
        reward, components = self.objective.reward(s)
        info.update({f"reward_{k}": v for k, v in components.items()})
        terminated = self.objective.terminated(s)
        if s.goal_reached and self.world.goal_advance is not None:
            self._goals_reached += 1
            self.set_goal((s.goal[0], s.goal[1] + self.world.goal_advance))
        elif s.goal_reached:
            self._goals_reached = max(self._goals_reached, 1)
        info["goals_reached"] = self._goals_reached
        return obs, float(reward), bool(terminated), False, info

    def set_goal(self, goal_xy: tuple[float, float]) -> None:
        """Move the goal to ``goal_xy`` in the episode's task frame (the composer sets each leg's goal)."""
        self._goal = np.array(goal_xy, dtype=np.float64)
        wx, wy, _ = self._frame.points_to_world(np.array([goal_xy[0], goal_xy[1], 0.0]))
        self.arena.move_goal_marker(float(wx), float(wy))

    @property
    def task_frame(self) -> TaskFrame:
        """The episode's task frame, described in world coordinates."""
        return self._frame

    @property
    def wheel_friction(self) -> float:
        """The episode's wheel friction multiplier (1 = the URDF's), drawn at reset when given a range."""
        return self.car.wheel_friction

    @property
    def goal(self) -> np.ndarray:
        """(2,) the current goal in the task frame."""
        return self._goal.copy()

    def car_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The car's base position (3,) and orientation quaternion (x, y, z, w) (4,), world frame."""
        position, orientation = self._base_pose(self.car.body)
        return np.asarray(position, dtype=np.float64), np.asarray(orientation, dtype=np.float64)

    @property
    def car_parts(self) -> tuple[CarPart, ...]:
        """The car's drawn links (chassis, steering hinges, wheels, lidar) with their meshes."""
        return self.car.parts.parts

    def car_part_poses(self) -> np.ndarray:
        """``(len(car_parts), 7)``: each part's position and quaternion (x, y, z, w) relative to ``car_pose``."""
        return self.car.parts.poses()

    def wall_boxes(self) -> np.ndarray:
        """``(n, 2, 3)``: centre and half sizes (world frame, m) of this episode's standing walls."""
        return self.arena.wall_boxes()

    def lidar_origin(self) -> np.ndarray:
        """(3,) where the lidar's rays start, world frame."""
        return np.asarray(self.arena.client.getLinkState(self.car.body, self.car.lidar_link)[0], dtype=np.float64)

    def render(self):
        """An RGB frame (240, 320, 3) uint8 from a chase camera, through PyBullet's TinyRenderer."""
        if self.render_mode != "rgb_array":
            return None
        return self.arena.chase_camera_frame()

    def close(self):
        """Disconnect this env's PyBullet client."""
        if getattr(self, "arena", None) is not None:
            self.arena.close()
            self.arena = None

    # -- internals ----------------------------------------------------------------------------
    def _observe(self, collided: bool, action: np.ndarray | None = None) -> tuple[np.ndarray, dict]:
        frame = self._frame
        pos, orn = self._base_pose(self.car.body)
        lin, ang = self._base_velocity(self.car.body)
        rows = np.array((pos, lin, ang))
        rows[0] -= frame.origin_xyz
        position, linear, angular = frame.vectors_to_frame(rows)  # one matmul for all three
        orientation = frame.quaternion_to_frame(np.asarray(orn))
        fraction, hits = self.lidar.scan(self.np_random)
        planar = math.hypot(self._goal[0] - position[0], self._goal[1] - position[1])
        self._situation = s = Situation(
            position=position,
            orientation=orientation,
            linear_velocity=linear,
            angular_velocity=angular,
            goal=self._goal,
            start_goal_distance=self._start_goal_distance,
            top_speed=TOP_SPEED,
            collided=collided,
            goal_reached=planar <= self.goal_radius,
            action=np.zeros(2) if action is None else action,
            clearance_ahead=self.lidar.clearance_ahead(),
            target_heading=self._target_heading,
        )
        obs = np.empty(OBS_SIZE, dtype=np.float32)
        obs[0:3] = position
        obs[3:7] = orientation
        obs[7] = self.objective.goal_feature(s)
        obs[8:11] = linear
        obs[11:14] = angular
        obs[OBS_LAYOUT["lidar_hit_fraction"]] = fraction
        obs[OBS_LAYOUT["lidar_hit_point"]] = frame.points_to_frame(hits).ravel()
        info = {
            "collided": collided,
            "goal_reached": s.goal_reached,
            "goal_distance": planar,
            "speed": math.hypot(linear[0], linear[1]),
            "goal": self._goal.copy(),
            "goals_reached": self._goals_reached,
            "finish_error": float(self.objective.finish_error(s)),
            "settled": bool(self.objective.settled(s)),
        }
        return obs, info

