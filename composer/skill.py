"""What the composer runs: a primitive's policy with its identity and hand-off conditions."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from envs import ACTION_SIZE, OBS_SIZE
from primitives import Condition, get_spec

if TYPE_CHECKING:
    from composer.task import Task

SCRIPTED_VERSION = "scripted"
"""The version name that selects the hand-written ``GoalSeekingController`` instead of an export."""


class Policy(Protocol):
    """Anything that maps a primitive's observation to an action (an ``OnnxPolicy``, a script)."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions ``(2,)`` or ``(batch, 2)`` in [-1, 1] for observations ``(414,)`` or ``(batch, 414)``."""
        ...


@dataclass(frozen=True)
class Skill:
    """A primitive ready to run in a task.

    Attributes:
        primitive: the registered primitive's name, e.g. ``"forward-to-goal"``.
        version: the exported version, or ``"scripted"`` for the hand-written controller.
        policy: what computes the actions; sees observations ``(414,)`` in the step's task frame.
        algorithm: how it was made (``"TD3"``, ``"DDPG"``, ``"scripted"``), the table's agent column.
        initiation: conditions under which it may start (its manifest's, checked at hand-offs).
        success: conditions that count as reaching its goal (for success rate and steps to goal).
        manifest: the export's manifest, empty for a scripted skill.
        goal_feature: what its observation's goal value is (``composer.frames.GOAL_FEATURES``): the
            thesis's ``distance`` unless the manifest says ``signed-distance``.
    """

    primitive: str
    version: str
    policy: Policy
    algorithm: str = "unknown"
    initiation: tuple[Condition, ...] = ()
    success: tuple[Condition, ...] = ()
    manifest: Mapping[str, Any] = field(default_factory=dict)
    goal_feature: str = "distance"

    @property
    def ref(self) -> str:
        """``primitive@version``, as the command line spells it."""
        return f"{self.primitive}@{self.version}"

    def act(self, obs: np.ndarray) -> np.ndarray:
        """One action ``(2,)`` float64 in [-1, 1] for one observation ``(414,)``; bad outputs raise ValueError."""
        obs = np.asarray(obs, dtype=np.float32)
        if obs.shape != (OBS_SIZE,):
            raise ValueError(f"observation has shape {obs.shape}, primitive {self.ref!r} expects ({OBS_SIZE},)")
        action = np.asarray(self.policy.act(obs), dtype=np.float64).reshape(-1)
        if action.shape != (ACTION_SIZE,) or not np.isfinite(action).all():
            raise ValueError(
                f"primitive {self.ref!r} returned {action.tolist()}; expected {ACTION_SIZE} finite values in [-1, 1]"
            )
        return np.clip(action, -1.0, 1.0)


def parse_skill_ref(ref: str) -> tuple[str, str | None]:
    """Split ``"name[@version]"`` into name and version (None when absent)."""
    name, sep, version = ref.strip().partition("@")
    if not name or (sep and not version):
        raise ValueError(f"primitive reference {ref!r} is malformed; expected NAME or NAME@VERSION")
    return name, version or None


def conditions_from(entries: Sequence[Mapping[str, Any]] | None, where: str) -> tuple[Condition, ...]:
    """``Condition``s from a manifest's list of dicts (quantity, op, value, optional description)."""
    out = []
    for entry in entries or ():
        try:
            quantity, op, value = str(entry["quantity"]), str(entry["op"]), float(entry["value"])
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(
                f"{where}: condition {entry!r} is malformed ({error}); expected quantity, op, value"
            ) from None
        out.append(Condition(quantity, op, value, str(entry.get("description", ""))))
    return tuple(out)


def skill_from_policy(policy: Any, primitive: str | None = None, version: str | None = None) -> Skill:
    """Wrap a loaded policy (anything with ``act`` and a ``manifest`` dict) as a ``Skill``.

    Identity and conditions come from the manifest (``primitive``, ``version``, ``algorithm``,
    ``initiation``, ``success``); conditions the manifest lacks come from the primitive's spec.
    """
    manifest = dict(policy.manifest)
    name = str(manifest.get("primitive", primitive or ""))
    if not name:
        raise ValueError("the loaded policy's manifest names no primitive; expected a 'primitive' field")
    spec = get_spec(name)
    where = f"manifest of {name}@{manifest.get('version', version)}"
    initiation = conditions_from(manifest.get("initiation"), where) if "initiation" in manifest else spec.initiation
    success = conditions_from(manifest.get("success"), where) if "success" in manifest else spec.success
    return Skill(
        primitive=name,
        version=str(manifest.get("version", version or "unknown")),
        policy=policy,
        algorithm=str(manifest.get("algorithm", "unknown")).upper(),
        initiation=initiation,
        success=success,
        manifest=manifest,
        goal_feature=str(manifest.get("goal_feature", "distance")),
    )


def scripted_skill(primitive: str = "forward-to-goal") -> Skill:
    """The primitive's scripted baseline (its spec's ``baseline``) behind the skill interface (no export needed).

    It reads the goal value its primitive's measure defines (``goal_feature_kind``: a turn's heading error).
    """
    spec = get_spec(primitive)
    if spec.baseline is None:
        raise ValueError(f"primitive {primitive!r} names no scripted baseline in its spec")
    feature = spec.measure().goal_feature_kind if spec.measure is not None else "distance"
    return Skill(primitive, SCRIPTED_VERSION, spec.baseline(), "scripted", spec.initiation, spec.success,
                 goal_feature=feature)


def load_skill(primitive: str, version: str | None = None) -> Skill:
    """The registered primitive's exported actor (latest version when ``version`` is None), as a ``Skill``.

    ``version="scripted"`` gives the hand-written controller instead.
    """
    get_spec(primitive)  # an unknown name fails here, with the registered names
    if version == SCRIPTED_VERSION:
        return scripted_skill(primitive)
    ref = primitive if version is None else f"{primitive}@{version}"
    try:
        from primitives import load  # the registry's loader; imported late so tests need no store
    except ImportError as error:
        raise ValueError(f"cannot load {ref!r}: the registry has no loader ({error}); use version 'scripted'") from None
    return skill_from_policy(load(ref), primitive, version)


def skills_for(task: Task, *, scripted: bool = False, loader: Callable[..., Skill] = load_skill) -> list[Skill]:
    """One skill per step of ``task`` (each primitive and version loaded once), before anything runs.

    ``scripted`` runs every step with the scripted controller; ``loader(primitive, version)`` loads
    the others. A version that cannot be loaded is reported with the step's line in the task file.
    """
    cache: dict[tuple[str, str | None], Skill] = {}
    skills = []
    for i, step in enumerate(task.steps):
        key = (step.primitive, SCRIPTED_VERSION if scripted else step.version)
        if key not in cache:
            try:
                cache[key] = loader(*key)
            except (ValueError, LookupError, FileNotFoundError) as error:
                raise ValueError(
                    f"{task.source}:{step.line}: step {i + 1} {step.name!r}: cannot load {step.ref!r}: {error}"
                ) from None
        skills.append(cache[key])
    return skills


__all__ = [
    "SCRIPTED_VERSION",
    "Policy",
    "Skill",
    "load_skill",
    "parse_skill_ref",
    "scripted_skill",
    "skill_from_policy",
    "skills_for",
]
