"""Where the reverse primitive trains and is tested, as data (``envs.maneuver.ManeuverDistribution``)."""

from __future__ import annotations

from dataclasses import replace

from envs.maneuver import ManeuverDistribution

REVERSE_VARIED = ManeuverDistribution(
    name="reverse-varied",
    description="Back out 0.5-3 m from rest, in the open or a corridor 1.4-5 m wide, a wall 0.4-3 m ahead or "
    "none, lidar noise and dropout, wheel grip 0.6-1.4x.",
    maneuver="reverse",
    command=(0.5, 3.0),
    half_width=(0.7, 2.5),
    front_gap=(0.4, 3.0),
    yaw_jitter=0.15,
)

REVERSE_OPEN = replace(
    REVERSE_VARIED, name="reverse-open", side_walls=0.0, front_wall=0.0, lidar_noise_std=(0.0, 0.0),
    lidar_dropout=(0.0, 0.0), wheel_friction=(1.0, 1.0), tags=("eval",),
    description="Back out 0.5-3 m on open ground, nominal grip.",
)

REVERSE_DEAD_END = replace(
    REVERSE_VARIED, name="reverse-dead-end", side_walls=1.0, half_width=(0.7, 1.1), front_wall=1.0,
    front_gap=(0.4, 1.0), command=(1.0, 3.0), tags=("eval",),
    description="Back 1-3 m out of a dead end 1.4-2.2 m wide whose end wall stands 0.4-1 m ahead.",
)

WORLDS = (REVERSE_VARIED, REVERSE_OPEN, REVERSE_DEAD_END)
