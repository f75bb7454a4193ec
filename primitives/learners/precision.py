"""How the updates compute: flat float32 master weights, an optional bfloat16 working copy, fused Adam.

A ``Trained`` network keeps all its weights in one flat float32 buffer (the module's parameters
are views into it), so the optimiser step, the soft target update and the refresh of the working
copy are each one fused operation instead of one per tensor. The update computes with
``module``: the network itself in float32 mode, or a copy held in bfloat16, which CPUs with AMX or
AVX512-BF16 multiply several times faster (products still accumulate in float32; bfloat16 rounds
their inputs to 8 significant bits). The optimiser, the soft target updates and every saved or
exported network stay float32.
"""

from __future__ import annotations

import copy

import torch
from torch import nn

DTYPES = {"float32": torch.float32, "bfloat16": torch.bfloat16}
"""``LearnerConfig.matmul_dtype`` name -> torch dtype."""


def _flatten(module: nn.Module, dtype: torch.dtype) -> torch.Tensor:
    """Move ``module``'s parameters into one flat ``dtype`` tensor they become views of; returns it."""
    params = list(module.parameters())
    flat = torch.cat([p.detach().reshape(-1).to(dtype) for p in params])
    offset = 0
    for p in params:
        p.data = flat[offset : offset + p.numel()].view_as(p)
        offset += p.numel()
    return flat


class Trained:
    """A float32 network ``net`` as an update uses it.

    Attributes:
        net: the float32 network (optimised, soft-updated, saved); its parameters view ``flat``.
        flat: ``(n_weights,)`` float32, every weight of ``net``.
        module: what the update calls: ``net`` itself (float32) or its copy in ``dtype`` (inputs of
            ``dtype``).
        dtype: the working precision.
        optimizer: Adam over ``flat`` (None for a target network, which only follows).
    """

    def __init__(self, net: nn.Module, dtype: torch.dtype, lr: float | None = None) -> None:
        self.net, self.dtype = net, dtype
        working = None if dtype == torch.float32 else copy.deepcopy(net)
        self.flat = _flatten(net, torch.float32)
        self.module = net
        self._working_flat: torch.Tensor | None = None
        if working is not None:
            self._working_flat = _flatten(working.to(dtype), dtype)
            self.module = working
        self._params = list(self.module.parameters())
        self.optimizer = None
        if lr is not None:
            self.flat.grad = torch.zeros_like(self.flat)
            self.optimizer = torch.optim.Adam([self.flat], lr=lr, fused=True)

    def step(self, loss: torch.Tensor) -> None:
        """One Adam step on ``d loss / d weights``, then refresh ``module``.

        The gradient is taken through ``module`` only: other networks in the graph (a critic under
        the actor's loss) get none.
        """
        grads = torch.autograd.grad(loss, self._params)
        torch.cat([g.reshape(-1) for g in grads], out=self.flat.grad)  # casts to float32 on the way
        self.optimizer.step()
        self.sync()

    def follow(self, online: Trained, tau: float) -> None:
        """Soft update toward ``online``: ``w <- (1 - tau) w + tau w_online``, then refresh ``module``."""
        with torch.no_grad():
            self.flat.lerp_(online.flat, tau)
        self.sync()

    def sync(self) -> None:
        """Refresh the working copy from ``flat`` (nothing to do in float32)."""
        if self._working_flat is not None:
            with torch.no_grad():
                self._working_flat.copy_(self.flat)
