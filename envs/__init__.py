"""The simulator side: the differential-drive racecar, its lidar, its worlds and task frames; no learning."""

from envs.arena import TIME_STEP
from envs.diff_drive_env import DiffDriveEnv
from envs.frame import TaskFrame, reframe_observation
from envs.layout import ACTION_SIZE, NUM_RAYS, OBS_LAYOUT, OBS_LIMIT, OBS_SIZE
from envs.objective import Objective, Situation
from envs.racecar import TOP_SPEED
from envs.spaces import validate_action
from envs.vector_env import DiffDriveVectorEnv
from envs.worlds import WORLDS, Wall, World, get_world

__all__ = [
    "ACTION_SIZE",
    "NUM_RAYS",
    "OBS_LAYOUT",
    "OBS_LIMIT",
    "OBS_SIZE",
    "TIME_STEP",
    "TOP_SPEED",
    "WORLDS",
    "DiffDriveEnv",
    "DiffDriveVectorEnv",
    "Objective",
    "Situation",
    "TaskFrame",
    "Wall",
    "World",
    "get_world",
    "reframe_observation",
    "validate_action",
]
