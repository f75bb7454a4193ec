"""Where the stop primitive trains and is tested, as data (``envs.maneuver.ManeuverDistribution``)."""

from __future__ import annotations

from dataclasses import replace

from envs.maneuver import ManeuverDistribution

STOP_VARIED = ManeuverDistribution(
    name="stop-varied",
    description="Stop from 0.3-1 m/s within 0.4-1.5 m, in the open or a corridor 1.4-5 m wide, a wall 1.6-4 m "
    "ahead or none, lidar noise and dropout, wheel grip 0.6-1.4x.",
    maneuver="stop",
    command=(0.4, 1.5),
    start_speed=(0.3, 1.0),
    half_width=(0.7, 2.5),
    front_gap=(1.6, 4.0),
)

STOP_OPEN = replace(
    STOP_VARIED, name="stop-open", side_walls=0.0, front_wall=0.0, lidar_noise_std=(0.0, 0.0),
    lidar_dropout=(0.0, 0.0), wheel_friction=(1.0, 1.0), tags=("eval",),
    description="Stop from 0.3-1 m/s within 0.4-1.5 m on open ground, nominal grip.",
)

STOP_LOW_GRIP = replace(
    STOP_VARIED, name="stop-low-grip", wheel_friction=(0.5, 0.7), start_speed=(0.7, 1.0), command=(0.4, 0.8),
    tags=("eval",),
    description="Stop from 0.7-1 m/s within 0.4-0.8 m on slippery wheels (grip 0.5-0.7x).",
)

WORLDS = (STOP_VARIED, STOP_OPEN, STOP_LOW_GRIP)
