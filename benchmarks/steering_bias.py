r"""Where a learned forward-to-goal loses the thesis's equation 4: its steering at rest, and its heading at cruise.

Steering at rest does not move the car, so no reward tells a learner what to steer before it moves;
the steering hinge's angle is not in the 414 observations, so whatever it steers at step 0 is hidden
state it then drives with. This measures, per skill, in ``--world`` (default boundary-free, where the
goal is straight ahead up to the start's small heading offset), with episode k reset with seed k for
every skill:

- the first action's steering, beside the scripted controller's at the same reset (it steers toward
  the goal's bearing, ``2 sin(bearing)``);
- at cruise (planar speed 0.8-1.0 m/s): the share of steps where equation 4 charges its -1 (summed
  angular speeds over 0.09 rad/s), the mean absolute yaw rate and the mean absolute steering;
- over the episode: the steps equation 4 charges and the steps the car moves (planar speed over
  ``REST_SPEED``): a car that arrives early and holds still moves on few of its 400 steps; the charged
  steps by phase: the launch (moving, before the first cruise step), cruise, and the approach (moving,
  after the last cruise step), and the mean step-to-step change of the steering while moving;
- the thesis reward (equations 1-5) per episode;
- the approach: its length (steps from the last cruise step to the first at rest) and its speed against the
  distance to the goal before the car first comes to rest, binned by ``PROFILE_BIN`` m over the last
  ``PROFILE_SPAN`` m and averaged over the episodes (``OUT/NAME.png``): a crisp stop holds its speed nearer
  the goal and stops in fewer steps, and equation 4 charges the rocking of every step the car still moves.

    .venv/bin/python benchmarks/steering_bias.py [--skills forward-to-goal@7 runs/skill/alone-s0 ...] \
        [--world boundary-free] [--episodes 20] [--out benchmarks/results] [--name NAME]

A skill is ``primitive@version`` (an export, ``@scripted`` the controller), a training run's directory or one of
its actor files (``benchmarks/variation_sweep.skill_for``). Writes ``OUT/NAME.md``, ``.json`` and ``.png`` (default
``steering_bias``, ``steering_bias_WORLD`` for a world other than boundary-free).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from command_line import made_by
from matplotlib.figure import Figure
from variation_sweep import skill_for

import primitives
from composer import NullObserver, TaskRunner
from composer.runner import make_task_env
from composer.transfer import transfer_task
from envs import TIME_STEP
from envs.frame import yaw_of
from envs.objective import REST_SPEED
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.tables import markdown_table

CRUISE = (0.8, 1.0)
"""Planar speeds (m/s) counted as cruising."""
PROFILE_SPAN, PROFILE_BIN = 1.5, 0.05
"""The approach profile's reach before the goal and its bin width (m)."""


class TickLog(NullObserver):
    """Keeps every tick of the episode running."""

    def __init__(self) -> None:
        self.ticks: list = []

    def episode_started(self, event) -> None:
        """Forget the previous episode."""
        self.ticks = []

    def ticked(self, tick) -> None:
        """Keep the tick."""
        self.ticks.append(tick)


def measure(ref: str, world: str, episodes: int) -> list[dict]:
    """One dict per episode: first steering, cruise statistics and the thesis reward."""
    task = transfer_task(world)
    env = make_task_env(task)
    dt = env.unwrapped.physics_substeps * TIME_STEP
    log = TickLog()
    try:
        runner = TaskRunner(task, [skill_for(ref)], observer=log, env=env)
        rows = []
        for k in range(episodes):
            result = runner.run_episode(k, k)
            steer = np.array([t.policy_action[1] for t in log.ticks])
            pos = np.array([t.car_position[:2] for t in log.ticks])
            heading = np.unwrap([yaw_of(t.car_orientation) for t in log.ticks])
            speed = np.r_[0.0, np.linalg.norm(np.diff(pos, axis=0), axis=1) / dt]
            yaw_rate = np.r_[0.0, np.diff(heading) / dt]
            eq4 = np.array([t.reward_components.get("angular_velocity", np.nan) for t in log.ticks])
            cruise = (speed >= CRUISE[0]) & (speed <= CRUISE[1])
            moving, charged = speed > REST_SPEED, eq4 <= -1.0
            cruising = np.flatnonzero(cruise)
            first, last = (cruising[0], cruising[-1]) if cruising.size else (len(speed), len(speed))
            step = np.arange(len(speed))
            resting = np.flatnonzero(~moving & (step > last))
            stopped = resting[0] if resting.size else len(speed)
            distance = np.array([t.goal_distance for t in log.ticks])
            rows.append({"skill": ref, "episode": k, "first_steering": float(steer[0]),
                         "cruise_steps": int(cruise.sum()),
                         "cruise_eq4_charged": float(np.mean(eq4[cruise] <= -1.0)) if cruise.any() else np.nan,
                         "cruise_abs_yaw_rate": float(np.mean(np.abs(yaw_rate[cruise]))) if cruise.any() else np.nan,
                         "cruise_abs_steering": float(np.mean(np.abs(steer[cruise]))) if cruise.any() else np.nan,
                         "eq4_charged_steps": int(np.sum(charged)), "moving_steps": int(np.sum(moving)),
                         "eq4_charged_launch": int(np.sum(charged & moving & (step < first))),
                         "eq4_charged_cruise": int(np.sum(charged & cruise)),
                         "eq4_charged_approach": int(np.sum(charged & moving & (step > last))),
                         "moving_steering_change": float(np.mean(np.abs(np.diff(steer)[moving[1:]])))
                         if moving[1:].any() else np.nan,
                         "approach_steps": int(stopped - last - 1) if cruising.size else np.nan,
                         "approach_profile": approach_profile(distance[:stopped], speed[:stopped]),
                         "thesis_reward": float(result.reward)})
        return rows
    finally:
        env.close()


def approach_profile(distance: np.ndarray, speed: np.ndarray) -> list[float]:
    """Mean speed per ``PROFILE_BIN`` of distance to the goal over the last ``PROFILE_SPAN`` m (NaN: none there)."""
    bins = np.floor(distance / PROFILE_BIN).astype(int)
    count = round(PROFILE_SPAN / PROFILE_BIN)
    return [float(speed[bins == b].mean()) if np.any(bins == b) else np.nan for b in range(count)]


def plot(rows: dict[str, list[dict]], world: str, path: Path) -> None:
    """Each skill's approach profile, the mean over its episodes, to ``path``."""
    figure = Figure(figsize=(6.5, 4.0), layout="constrained")
    ax = figure.subplots()
    centres = (np.arange(round(PROFILE_SPAN / PROFILE_BIN)) + 0.5) * PROFILE_BIN
    for ref, episodes in rows.items():
        profile = np.nanmean([r["approach_profile"] for r in episodes], axis=0)
        steps = np.nanmean([r["approach_steps"] for r in episodes])
        ax.plot(centres, profile, marker=".", label=f"{ref} ({steps:.0f} approach steps)")
    ax.invert_xaxis()
    ax.set(xlabel="distance to the goal (m)", ylabel="planar speed (m/s), before the first rest",
           title=f"Approach to the goal, {world}")
    ax.legend(fontsize=7)
    figure.savefig(path, dpi=110)


def summary(rows: list[dict], scripted_first: np.ndarray) -> list[str]:
    first = np.array([r["first_steering"] for r in rows])
    offset = first - scripted_first
    return [rows[0]["skill"], f"{first.min():+.2f} to {first.max():+.2f}", f"{offset.mean():+.2f}",
            f"{np.nanmean([r['cruise_eq4_charged'] for r in rows]):.0%}",
            f"{np.nanmean([r['cruise_abs_yaw_rate'] for r in rows]):.3f}",
            f"{np.nanmean([r['cruise_abs_steering'] for r in rows]):.3f}",
            f"{np.mean([r['eq4_charged_steps'] for r in rows]):.0f}",
            " / ".join(f"{np.mean([r[f'eq4_charged_{phase}'] for r in rows]):.0f}"
                       for phase in ("launch", "cruise", "approach")),
            f"{np.nanmean([r['moving_steering_change'] for r in rows]):.3f}",
            f"{np.mean([r['moving_steps'] for r in rows]):.0f}",
            f"{np.nanmean([r['approach_steps'] for r in rows]):.0f}",
            f"{np.mean([r['thesis_reward'] for r in rows]):.1f}"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--skills", nargs="+", default=["forward-to-goal@7"])
    parser.add_argument("--world", default="boundary-free")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--name", default=None, help="the results' file name (default: steering_bias[_WORLD])")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    rows = {ref: measure(ref, args.world, args.episodes) for ref in ["forward-to-goal@scripted", *args.skills]}
    scripted_first = np.array([r["first_steering"] for r in rows["forward-to-goal@scripted"]])
    header = ["skill", "steering at step 0", "minus the controller's, mean", "cruise steps charged by eq 4",
              "cruise mean abs yaw rate (rad/s)", "cruise mean abs steering", "steps charged by eq 4",
              "of them launch / cruise / approach", "steering change per step, moving", "steps moving",
              "approach steps", "thesis reward"]
    table = [summary(r, scripted_first) for r in rows.values()]
    name = args.name or ("steering_bias" if args.world == "boundary-free" else f"steering_bias_{args.world}")
    text = "\n".join([
        "# Steering at rest and heading at cruise: where equation 4 is lost", "",
        f"{made_by(__file__, argv)}: episode k reset with seed k for every skill; cruise = planar speed "
        f"{CRUISE[0]}-{CRUISE[1]} m/s; launch = moving before the first cruise step, approach = moving after the "
        "last; approach steps = from the last cruise step to the first at rest.", "",
        markdown_table(header, table), "", f"![approach profile]({name}.png)", ""])
    atomic_write_json(args.out / f"{name}.json", {"world": args.world, "rows": rows})
    atomic_write_text(args.out / f"{name}.md", text)
    plot(rows, args.world, args.out / f"{name}.png")
    print(text)
    return 0


if __name__ == "__main__":
    assert primitives  # registers every primitive
    raise SystemExit(main())
