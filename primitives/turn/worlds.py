"""Where the turn primitive trains and is tested, as data (``envs.maneuver.ManeuverDistribution``)."""

from __future__ import annotations

import math
from dataclasses import replace

from envs.maneuver import ManeuverDistribution

TURN_VARIED = ManeuverDistribution(
    name="turn-varied",
    description="Turn 30-120 degrees left or right from rest or rolling (0-0.5 m/s), in the open or between "
    "walls 1.6-3 m out with a wall 1.5-4 m ahead, lidar noise and dropout, wheel grip 0.6-1.4x.",
    maneuver="turn",
    command=(math.radians(30), math.radians(120)),
    mirror=True,
    start_speed=(0.0, 0.5),
)

TURN_OPEN = replace(
    TURN_VARIED, name="turn-open", side_walls=0.0, front_wall=0.0, lidar_noise_std=(0.0, 0.0),
    lidar_dropout=(0.0, 0.0), wheel_friction=(1.0, 1.0), tags=("eval",),
    description="Turn 30-120 degrees left or right on open ground, from rest or rolling, nominal grip.",
)

TURN_CORNER = replace(
    TURN_VARIED, name="turn-corner", side_walls=0.0, front_wall=1.0, front_gap=(1.3, 2.0), start_speed=(0.0, 0.2),
    tags=("eval",),
    description="Turn 60-120 degrees in front of a wall 1.3-2 m ahead, as at a corridor's corner.",
    command=(math.radians(60), math.radians(120)),
)

WORLDS = (TURN_VARIED, TURN_OPEN, TURN_CORNER)
