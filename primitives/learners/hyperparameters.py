"""The base of every learner's hyperparameter dataclass (``LearnerConfig``, ``PPOConfig``).

A learner's hyperparameters are one frozen dataclass whose fields each carry a default and their
meaning, declared together with ``hyperparameter(default, help)`` (the help lives in the field's
``metadata``, where ``dataclasses.fields`` finds it). A plain field is still a hyperparameter, only
without help. The base gives every such dataclass the same ``replace``, ``to_dict``, ``from_dict``,
field listing and command-line parsing.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any, ClassVar, TypeVar

T = TypeVar("T", bound="Hyperparameters")


def hyperparameter(default: Any, help: str) -> Any:
    """A dataclass field with its ``default`` and its meaning, ``help`` (shown by ``--help``, kept in ``metadata``)."""
    return dataclasses.field(default=default, metadata={"help": help})


class Hyperparameters:
    """Mixin of a frozen hyperparameter dataclass.

    Class attributes a subclass may set:
        label: how errors name its fields ("hyperparameter", "PPO hyperparameter").
        added_fields: fields added after ``config.json``'s format was fixed, with the value a config
            written before them meant.
    """

    label: ClassVar[str] = "hyperparameter"
    added_fields: ClassVar[dict[str, Any]] = {}

    @classmethod
    def field_docs(cls) -> dict[str, str]:
        """Field name -> its help text ("" for a field declared without ``hyperparameter``), in order."""
        return {f.name: f.metadata.get("help", "") for f in dataclasses.fields(cls)}

    @classmethod
    def field_types(cls) -> dict[str, type]:
        """Field name -> its Python type (``tuple`` for a tuple of widths)."""
        hints = typing.get_type_hints(cls)
        return {f.name: typing.get_origin(hints[f.name]) or hints[f.name] for f in dataclasses.fields(cls)}

    @classmethod
    def parse_value(cls, name: str, text: str) -> Any:
        """A command-line string as field ``name``'s type (``400,300`` for tuples, true/false for booleans)."""
        types = cls.field_types()
        if name not in types:
            raise ValueError(f"unknown {cls.label} {name!r}; known: {', '.join(types)}")
        kind = types[name]
        try:
            if kind is bool:
                lowered = text.strip().lower()
                if lowered not in ("true", "false", "1", "0", "yes", "no"):
                    raise ValueError
                return lowered in ("true", "1", "yes")
            if kind is tuple:
                return tuple(int(part) for part in text.split(","))
            if kind is int:
                return int(float(text)) if "e" in text.lower() else int(text)
            return kind(text)
        except ValueError:
            raise ValueError(f"{name} expects a {kind.__name__}, got {text!r}") from None

    def replace(self: T, **overrides: Any) -> T:
        """A copy with some fields changed; an unknown name is refused with the known ones."""
        known = self.field_types()
        unknown = sorted(set(overrides) - set(known))
        if unknown:
            raise ValueError(f"unknown {self.label}(s) {unknown}; known: {', '.join(known)}")
        return dataclasses.replace(self, **overrides)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (tuples as lists)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls: type[T], data: dict[str, Any]) -> T:
        """Rebuild from ``to_dict`` output; unknown or missing names raise ValueError."""
        types = cls.field_types()
        data = {**cls.added_fields, **data}
        unknown, missing = sorted(set(data) - set(types)), sorted(set(types) - set(data))
        if unknown or missing:
            raise ValueError(f"{cls.label}s do not match this version: unknown {unknown}, missing {missing}")
        return cls(**{k: tuple(v) if types[k] is tuple else v for k, v in data.items()})


def check(name: str, value: Any, ok: bool, expected: str) -> None:
    """Refuse ``value`` of field ``name`` unless ``ok``, saying what was ``expected``."""
    if not ok:
        raise ValueError(f"{name} must be {expected}, got {value!r}")

