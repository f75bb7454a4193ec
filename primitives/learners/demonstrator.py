"""The scripted demonstrator of a ``warmup = "scripted"`` run: the primitive's baseline, with its settings changed.

The demonstrator drives the warm-up (plus the exploration noise), its transitions are the prior data
``prior_fraction`` samples, and ``prior_bc_weight`` pulls the actor toward its noise-free actions. Its
settings are the hyperparameter ``demonstrator``: ``field=value`` pairs separated by commas, naming
fields of the spec's baseline dataclass (``slow_radius=0.6`` for forward-to-goal's
``GoalSeekingController``). The baseline with its defaults stays the primitive's scripted bar
(``composer.skill.scripted_skill``); only training sees the changed one.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from primitives.assignments import parse_key_values


def demonstrator_settings(text: str) -> dict[str, Any]:
    """``"a=1,b=2"`` as ``{"a": 1, "b": 2}`` (values as JSON, else strings); ``""`` as ``{}``."""
    pairs = [pair for pair in text.split(",") if pair.strip()]
    return parse_key_values(pairs, "demonstrator")


def make_demonstrator(baseline: Any, text: str) -> Any:
    """``baseline(**settings)`` for the settings ``text``; a key that is not one of its fields is refused."""
    settings = demonstrator_settings(text)
    if settings:
        fields = dataclasses.fields(baseline) if dataclasses.is_dataclass(baseline) else ()
        defaults = {f.name: f.default for f in fields}
        unknown = sorted(set(settings) - set(defaults))
        if unknown:
            name = getattr(baseline, "__name__", repr(baseline))
            raise ValueError(f"demonstrator: {name} has no setting {', '.join(map(repr, unknown))}; "
                             f"known: {', '.join(sorted(defaults)) or 'none'}")
        for key, value in settings.items():
            numeric = isinstance(defaults[key], (int, float)) and not isinstance(defaults[key], bool)
            if numeric and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise ValueError(f"demonstrator: {key} must be a number (its default is {defaults[key]}), "
                                 f"got {value!r}")
    return baseline(**settings)
