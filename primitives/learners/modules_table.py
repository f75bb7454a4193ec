"""A table of named module factories, for the fixed parts a primitive plugs into its actor (encoders, shields)."""

from __future__ import annotations

from collections.abc import Callable

from torch import nn


class ModuleTable:
    """Name -> ``factory(obs_dim) -> nn.Module``; ``kind`` names the modules in its errors ("action shield")."""

    def __init__(self, kind: str, builtin: dict[str, Callable[[int], nn.Module]]) -> None:
        self.kind, self._factories = kind, dict(builtin)

    def register(self, name: str, factory: Callable[[int], nn.Module]) -> None:
        """Make ``factory`` available as ``name``; registering the same factory again is a no-op."""
        if self._factories.get(name, factory) is not factory:
            raise ValueError(f"an {self.kind} named {name!r} is already registered")
        self._factories[name] = factory

    def build(self, name: str, obs_dim: int) -> nn.Module:
        """The module called ``name`` for ``obs_dim`` observations, or a ValueError listing the known ones."""
        if name not in self._factories:
            raise ValueError(f"unknown {self.kind} {name!r}; known: {', '.join(sorted(self._factories))}")
        return self._factories[name](obs_dim)
