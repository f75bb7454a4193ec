"""Tasks made of primitives, the thesis's transfer tests, and Rerun recordings of every run."""

from composer.chaining import ChainReport, HandOff, check_chaining
from composer.events import NullObserver, RunObserver
from composer.guard import GuardConfig, GuardDecision, SafetyGuard
from composer.recording import EPISODE_TIMELINE, STEP_TIMELINE, RunRecorder, default_blueprint
from composer.results import EpisodeResult, StepOutcome
from composer.runner import TaskRunner, make_task_env
from composer.skill import SCRIPTED_VERSION, Policy, Skill, load_skill, parse_skill_ref, scripted_skill, skills_for
from composer.switch import ActionSwitch, SwitchConfig
from composer.task import Goal, Task, TaskStep, Until, shipped_tasks
from composer.task_parser import TaskError, load_task, parse_task
from composer.transfer import TransferConfig, TransferReport, TransferRow, evaluate, transfer_task

__all__ = [
    "EPISODE_TIMELINE",
    "SCRIPTED_VERSION",
    "STEP_TIMELINE",
    "ActionSwitch",
    "ChainReport",
    "EpisodeResult",
    "Goal",
    "GuardConfig",
    "GuardDecision",
    "HandOff",
    "NullObserver",
    "Policy",
    "RunObserver",
    "RunRecorder",
    "SafetyGuard",
    "Skill",
    "StepOutcome",
    "SwitchConfig",
    "Task",
    "TaskError",
    "TaskRunner",
    "TaskStep",
    "TransferConfig",
    "TransferReport",
    "TransferRow",
    "Until",
    "check_chaining",
    "default_blueprint",
    "evaluate",
    "load_skill",
    "load_task",
    "make_task_env",
    "parse_skill_ref",
    "parse_task",
    "scripted_skill",
    "shipped_tasks",
    "skills_for",
    "transfer_task",
]
