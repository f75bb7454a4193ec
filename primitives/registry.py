"""The primitive spec registry: name -> ``PrimitiveSpec``."""

from __future__ import annotations

from primitives.spec import PrimitiveSpec

_SPECS: dict[str, PrimitiveSpec] = {}


def register_primitive(spec: PrimitiveSpec) -> PrimitiveSpec:
    """Add ``spec`` under its name; registering a different spec under a taken name is an error."""
    existing = _SPECS.get(spec.name)
    if existing is not None and existing is not spec:
        raise ValueError(f"a primitive named {spec.name!r} is already registered")
    _SPECS[spec.name] = spec
    return spec


def get_spec(name: str) -> PrimitiveSpec:
    """The spec registered as ``name``, or a ValueError listing the registered ones."""
    try:
        return _SPECS[name]
    except KeyError:
        known = ", ".join(sorted(_SPECS)) or "none"
        raise ValueError(f"unknown primitive {name!r}; registered primitives: {known}") from None


def primitive_names() -> list[str]:
    """Names of every registered primitive, sorted."""
    return sorted(_SPECS)
