"""The forward-to-goal reward: the thesis's equations 1 to 5 (section 4.5), in the task frame."""

from __future__ import annotations

import math
from dataclasses import dataclass

from envs import Objective, Situation
from envs.objective import signed_goal_distance
from primitives.outcome import REST_SPEED

ANGULAR_THRESHOLD = 0.09
"""rad/s: above this summed |angular velocity| the angular component is -1 (equation 4)."""

ANGULAR_TERMS = ("yaw-ramp", "thesis", "thesis-approach")
"""``ArriveObjective.angular_term``: its ramp on the yaw rate (and tilt), equation 4 as the thesis has it, or
equation 4 on the goal's approach only (where the speed target v* slows for the goal) and the ramp elsewhere."""


@dataclass
class ForwardToGoalObjective(Objective):
    r"""Drive forward along +y to a goal ahead without touching a wall.

    | Component (``info`` key)       | Equation | Formula                                             | Range   |
    |--------------------------------|----------|-----------------------------------------------------|---------|
    | ``reward_collision``           | (1)      | -1 if the car touched a wall this step, else 1         | {-1, 1} |
    | ``reward_closeness``           | (2)      | 1 - |goal_y - y| / start distance, clipped           | [-1, 1] |
    | ``reward_linear_velocity``     | (3)      | 2 (v_y - |v_x|) / top speed, clipped                 | [-2, 2] |
    | ``reward_angular_velocity``    | (4)      | -1 if |w_x|+|w_y|+|w_z| > 0.09, else 1 - that sum  | [-1, 1] |
    | reward                         | (5)      | sum of the four / 5                                    | [-1, 1] |

    Choices where the thesis is ambiguous:
    - "current distance is the perpendicular distance between the car base and the goal": we take
      the distance along the goal axis (task +y), so sideways offset is left to equation 3.
    - Equation 4 is printed as ``1 - |Y| + |X| + |Z|``; the text says the reward "approaches 1 if
      angular velocities in all directions are suppressed to zero", so we read ``1 - (|X|+|Y|+|Z|)``.
    - What ends an episode is not stated. A collision ends it (``terminate_on_collision``, the
      thesis's "sharp -1 signal" then stops the run); reaching the goal does not by default
      (``terminate_on_goal``), matching its 400-step test episodes whose
      totals approach 240.
    - The goal feature in the observation ("distance to goal") is the planar distance to the goal.
    """

    terminate_on_collision: bool = True
    terminate_on_goal: bool = False
    angular_threshold: float = ANGULAR_THRESHOLD

    def reward(self, s: Situation) -> tuple[float, dict[str, float]]:
        """Equations 1 to 5 for one step."""
        collision = -1.0 if s.collided else 1.0
        closeness = 1.0 - abs(float(s.goal[1] - s.position[1])) / s.start_goal_distance
        closeness = min(1.0, max(-1.0, closeness))
        vx, vy = float(s.linear_velocity[0]) / s.top_speed, float(s.linear_velocity[1]) / s.top_speed
        linear = min(2.0, max(-2.0, 2.0 * (vy - abs(vx))))
        spin = float(abs(s.angular_velocity).sum())
        angular = -1.0 if spin > self.angular_threshold else 1.0 - spin
        components = {
            "collision": collision,
            "closeness": closeness,
            "linear_velocity": linear,
            "angular_velocity": angular,
        }
        return (collision + closeness + linear + angular) / 5.0, components

    def terminated(self, s: Situation) -> bool:
        """A collision ends the episode (by default); reaching the goal only if asked."""
        return (self.terminate_on_collision and s.collided) or (self.terminate_on_goal and s.goal_reached)

    def goal_feature(self, s: Situation) -> float:
        """Planar distance from the base to the goal (m)."""
        return math.hypot(s.goal[0] - s.position[0], s.goal[1] - s.position[1])


@dataclass
class ArriveObjective(Objective):
    r"""Arrive at the goal and stop there: equations 1 to 5 changed where they reward flying past it.

    The thesis's reward pays forward speed along +y everywhere, the goal's neighbourhood included, so
    a car that drives through the goal at full speed outscores one that stops on it (the shipped
    thesis-preset DDPG scores 235 in the boundary-free world ending 10 m past its goal). This is the
    ``tuned`` preset's reward; the thesis's own stays ``ForwardToGoalObjective``.

    With d the planar distance to the goal, D its value at the start, r the goal radius, v the
    planar velocity and v* = min(top speed, d / T, sqrt(2 a d), (c - c_stop) / T_wall) toward the goal, where T
    is ``approach_time``, a ``approach_deceleration`` (None, the default, leaves sqrt(2 a d) out), c the clearance
    straight ahead (``Situation.clearance_ahead``), c_stop ``stop_clearance`` (0, the default, leaves walls out
    of v*) and T_wall ``wall_approach_time`` (None, the default, is T):

    | Component (``info`` key)    | Thesis   | Formula here                                       | Range        |
    |-----------------------------|----------|----------------------------------------------------|--------------|
    | ``reward_collision``        | (1) same | -1 if the car touched a wall this step, else 1     | {-1, 1}      |
    | ``reward_closeness``        | (2)      | 1 - (d + k_c max(0, c_stop - c)) / D, clipped      | [-1, 1]      |
    | ``reward_linear_velocity``  | (3)      | 2 - 4 h(abs(v - v*)) / top speed, clipped          | [-2, 2]      |
    | ``reward_angular_velocity`` | (4)      | 1 - abs(yaw rate) / s_yaw - tilt / s_tilt, clipped | [-1, 1]      |
    |                             | (4) same | with ``angular_term = "thesis"``: equation 4       | [-1, 1]      |
    |                             | (4)      | ``"thesis-approach"``: (4) where d < T x top speed | [-1, 1]      |
    | ``reward_effort``           | new      | -w (throttle^2 + steering^2 / 4) - k abs(steering)  | [-1.25 w - k, 0] |
    | ``reward_arrival``          | new      | b (1 - d / r)^p at rest within r, else 0           | [0, b]       |
    | ``reward_crash``            | new      | -``collision_penalty`` on the step of a collision  | [-c, 0]      |
    | reward                      | (5)      | sum of the seven / 5                               |              |

    k_c is ``wall_creep_charge`` where a wall stands between the car and its goal (c < d), else 0 (its
    default is 0: 1 - d / D everywhere). h(e) is e, or with ``speed_tolerance`` t > 0 Huber's e^2 / 2t
    below t and e - t/2 above it.
    "At rest" is speed <= ``REST_SPEED``; w is ``effort_weight``, k ``steering_cost``; b is ``arrival_bonus``,
    p ``arrival_precision``; s_yaw is ``yaw_rate_scale``; tilt is abs(roll rate) + abs(pitch rate) and s_tilt
    ``tilt_rate_scale`` (0, the default, leaves tilting uncharged).

    Its goal feature (``obs[7]``) is the planar distance signed: negative once the car is past the
    goal along the task frame's +y (``goal_feature_kind = "signed-distance"``).

    Why each change (evidence in ``benchmarks/results/forward_to_goal_skill_at7.md``):
    - (2) and (3) measure toward the goal, not along +y. (3) pays for driving at the velocity v*
      that heads for the goal at top speed and slows in proportion to the distance over its last
      ``approach_time`` x top speed metres (0.6 m): full marks at rest on the goal, none for flying
      past it. A first version paid speed toward the goal outside the radius and charged any motion
      inside it; its actors hovered just outside the radius, where the pay flipped sign. ``approach_time``
      0.3 s (slowing over about the last 0.3 m) arrives sooner: equation 4 charges the rocking of a moving chassis on
      most moving steps, so the thesis's measure pays most for a car at rest on the goal. Measured on 5 seeds it
      raised the thesis reward in boundary-free, and one seed drove into a wall 3 m before its goal in 3 of 10
      episodes, as the wall's stop below ran on the same time. With the wall's stop on 0.6 s
      (``wall_approach_time``) no seed touched that wall, but one arrived in 90% of the training world's episodes
      and the mean did not rise, so the tuned preset kept 0.6 s for both (its walls are on 0.5 s since the shield)
      (``benchmarks/results/forward_to_goal_skill.md``). A gentler 0.9 s (5 seeds, walls kept at 0.5 s) raised
      the worst seed in every unseen world but not the mean, and one seed missed its goal in two drawn
      variations (``forward_to_goal_skill_v42.md``, ``variation_sweep_v42.md``).
    - (4): the thesis's threshold of 0.09 rad/s on the summed angular speeds is crossed by the
      chassis's pitch whenever the car accelerates, so the term is -1 on almost every moving step and
      cancels the speed term: standing still was the learners' trap. Only turning (yaw) costs here.
      With the default scale of 1 rad/s the actors weaved and zig-zagged their steering on the way
      (yaw rate over 0.09 rad/s on half the steps, against 2% for the scripted controller), which
      equation 4 charges; the tuned preset sets 0.1 rad/s, so the term is -1 from 0.2 rad/s.
      ``tilt_rate_scale`` charges the chassis's rocking too, as equation 4 does, but by a ramp
      rather than its step at 0.09 rad/s. ``angular_term = "thesis"`` keeps equation 4 itself (-1 above
      ``angular_threshold`` on the summed angular speeds): with (3) paying for the speed target, standing
      still at the start costs -2 a step on (3), so the trap above is gone, and the actor is charged for the
      rolling that its steering corrections cause, which the thesis's measure charges. Before the action shield,
      two seeds in five drove into a wall before their goal with it. With the shield (5 seeds) none did, and
      it charged the chassis's rocking as the car slows for its goal, where the lowest seeds lose the thesis
      reward (their worst seed's 223.7 in boundary-free became 236.9); but one seed then drove 0.6 m past its
      goal in a drawn variation (a 0.77 rad start offset, no side walls; a hard stop pitches the chassis,
      as the term charges any rocking). With a gentler stop as well (``approach_time`` 0.9 s, 5 seeds) that seed
      arrived there, but another did not set off for a goal 1 m ahead and arrived in 68% of the training
      world's episodes (the term charges the launch's pitch too). ``"thesis-approach"`` charges equation 4 only
      within ``approach_time`` x top speed of the goal, where the car slows, and the launch and cruise by the ramp:
      with the 0.9 s stop (5 seeds) every seed arrived in every world, held-out case and drawn variation, but two
      seeds failed compound tasks (one stopped where a side branch opens, one short of a lane change's goal), so
      the tuned preset keeps the yaw-rate ramp (``benchmarks/results/forward_to_goal_skill_v39.md``,
      ``variation_sweep_v39.md``, ``forward_to_goal_skill_v41.md``, ``forward_to_goal_skill_v43.md``,
      ``candidate_tasks_v43.md``).
      ``speed_tolerance`` (off by default): a charge on abs(v - v*) keeps its full slope down to a zero error,
      so a correction of a centimetre a second pays as much per unit as one of a metre; Huber's charge is
      quadratic below t, so the correction shrinks with the error. Tried against one seed's rocking on the goal
      (t = 0.2 m/s, 2 seeds): it did not end it; the cause was the goal's bearing flipping as the car crossed
      the goal (``goal-bearing-fade`` in ``primitives.forward_to_goal.features``).
    - arrival: a reward for the state the skill promises, at rest on the goal; with
      ``arrival_precision`` > 0 it grows toward the goal's centre (the closeness term alone pays
      little for the last decimetres of a long approach).
    - effort: a control cost, so that a car at rest holds still instead of dithering between full
      throttle forward and back. ``steering_cost`` charges steering by its size, not its square, so a
      small correction costs about as much per unit as a large one: the actors' steady small corrections
      (0.006-0.04 a step, the scripted controller's 0.001) roll the chassis, which equation 4 charges.
    - ``approach_deceleration``: d / T alone slows the car exponentially, so it never quite arrives: the last
      decimetres take most of the approach (d / T asks 0.1 m/s at 6 cm), and an actor that follows it creeps in.
      sqrt(2 a d) is the speed from which a constant deceleration a stops on the goal: a stop in finite time,
      full speed until 1 / 2a metres out (top speed 1 m/s). With it, T sets only the last centimetres, where
      d / T < sqrt(2 a d) (d < 2 a T^2), so that v* goes to zero smoothly and a car at rest a centimetre off
      the goal is not told to move at once.
    - ``stop_clearance``: with v* toward the goal alone, a car whose goal lies behind a wall is told to
      drive at full speed into it: standing before the wall earns -2 a step on (3), so driving on and
      ending the episode scores better than stopping. With the wall in v*, (3) pays for slowing to a
      stop ``stop_clearance`` before it, outside the lidar's 0.25 m blind zone (nearer walls read as
      open space). ``wall_approach_time`` gives that stop its own time constant, so that a car can arrive
      sooner at its goal (``approach_time`` 0.3 s) and still brake as early before a wall (0.6 s).
    - ``wall_creep_charge`` (off by default): where a wall stands before the goal, 1 - d / D still pays for
      every centimetre the car creeps toward the goal, that is toward the wall, inside its stop clearance; the
      actors crept until the wall was in the lidar's blind zone, read open space and drove into it (seeds 0 and
      3, one episode in ten of their training evaluations: a corridor 1.2-1.4 m wide, the start 0.5-0.6 rad off,
      a wall 1-3 m ahead). With k_c > 1 a step inside the clearance costs more closeness than it gains. A
      2-seed pilot with k_c = 2 did not end those collisions (one seed's actor drove into the wall at speed
      instead), so the tuned preset leaves it off.
    - crash (off by default): with equation 1 alone a collision costs 0.4 on its one step, about what
      driving at full speed earns over it, so where a wall blocks the goal driving into it scores as
      well as stopping before it; a penalty makes the collision cost more than the episode's rest.
    """

    terminate_on_collision: bool = True
    arrival_bonus: float = 1.0
    arrival_precision: float = 1.0
    approach_time: float = 0.6
    effort_weight: float = 0.0
    steering_cost: float = 0.0
    yaw_rate_scale: float = 1.0
    tilt_rate_scale: float = 0.0
    goal_radius: float = 0.5
    collision_penalty: float = 0.0
    stop_clearance: float = 0.0
    wall_approach_time: float | None = None
    approach_deceleration: float | None = None
    wall_creep_charge: float = 0.0
    speed_tolerance: float = 0.0
    angular_term: str = "yaw-ramp"
    angular_threshold: float = ANGULAR_THRESHOLD

    def __post_init__(self) -> None:
        if self.angular_term not in ANGULAR_TERMS:
            raise ValueError(f"angular_term {self.angular_term!r} is not one of {', '.join(ANGULAR_TERMS)}")
        if not (math.isfinite(self.speed_tolerance) and self.speed_tolerance >= 0.0):
            raise ValueError(f"speed_tolerance must be a finite number >= 0 (m/s), got {self.speed_tolerance}")
        if not (math.isfinite(self.wall_creep_charge) and self.wall_creep_charge >= 0.0):
            raise ValueError(f"wall_creep_charge must be a finite number >= 0, got {self.wall_creep_charge}")
        for name, unit in (("approach_time", "seconds"), ("wall_approach_time", "seconds"),
                           ("approach_deceleration", "m/s^2")):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a finite number of {unit} > 0, got {value}")

    def reward(self, s: Situation) -> tuple[float, dict[str, float]]:
        """The seven components and their sum / 5 for one step."""
        collision = -1.0 if s.collided else 1.0
        dx, dy = float(s.goal[0] - s.position[0]), float(s.goal[1] - s.position[1])
        distance = math.hypot(dx, dy)
        reach = distance
        if self.wall_creep_charge > 0.0 and s.clearance_ahead < distance:
            reach += self.wall_creep_charge * max(0.0, self.stop_clearance - s.clearance_ahead)
        closeness = min(1.0, max(-1.0, 1.0 - reach / s.start_goal_distance))
        vx, vy = float(s.linear_velocity[0]), float(s.linear_velocity[1])
        speed = min(s.top_speed, distance / self.approach_time)
        if self.approach_deceleration is not None:
            speed = min(speed, math.sqrt(2.0 * self.approach_deceleration * distance))
        if self.stop_clearance > 0.0:
            wall_time = self.approach_time if self.wall_approach_time is None else self.wall_approach_time
            speed = min(speed, max(0.0, s.clearance_ahead - self.stop_clearance) / wall_time)
        wanted = speed / max(distance, 1e-9)
        error = math.hypot(vx - wanted * dx, vy - wanted * dy) / s.top_speed
        tolerance = self.speed_tolerance / s.top_speed
        if error < tolerance:  # Huber: charged quadratically near zero, so a small error gets a small correction
            error = 0.5 * error * error / tolerance
        elif tolerance > 0.0:
            error -= 0.5 * tolerance
        linear = min(2.0, max(-2.0, 2.0 - 4.0 * error))
        on_approach = self.angular_term == "thesis-approach" and distance < self.approach_time * s.top_speed
        if self.angular_term == "thesis" or on_approach:
            spin = float(abs(s.angular_velocity).sum())
            angular = -1.0 if spin > self.angular_threshold else 1.0 - spin
        else:
            spin = abs(float(s.angular_velocity[2])) / self.yaw_rate_scale
            if self.tilt_rate_scale > 0.0:
                spin += (abs(float(s.angular_velocity[0])) + abs(float(s.angular_velocity[1]))) / self.tilt_rate_scale
            angular = min(1.0, max(-1.0, 1.0 - spin))
        at_rest = math.hypot(float(s.linear_velocity[0]), float(s.linear_velocity[1])) <= REST_SPEED
        throttle, steering = (float(v) for v in s.action)
        effort = -self.effort_weight * (throttle * throttle + 0.25 * steering * steering)
        effort -= self.steering_cost * abs(steering)
        arrival = 0.0
        if s.goal_reached and at_rest:
            arrival = self.arrival_bonus * max(0.0, 1.0 - distance / self.goal_radius) ** self.arrival_precision
        components = {
            "collision": collision,
            "closeness": closeness,
            "linear_velocity": linear,
            "angular_velocity": angular,
            "effort": effort,
            "arrival": arrival,
            "crash": -self.collision_penalty if s.collided else 0.0,
        }
        return sum(components.values()) / 5.0, components

    def terminated(self, s: Situation) -> bool:
        """A collision ends the episode (by default)."""
        return self.terminate_on_collision and s.collided

    goal_feature_kind = "signed-distance"

    def goal_feature(self, s: Situation) -> float:
        """Planar distance from the base to the goal (m), negative once the car is past the goal along +y.

        The thesis's unsigned distance cannot tell 1 m before the goal from 1 m past it: an actor that
        overshoots by a few centimetres then reads "goal ahead" and drives on. The sign tells it.
        """
        return signed_goal_distance(s.position, s.goal)
