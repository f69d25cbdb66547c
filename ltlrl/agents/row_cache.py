"""A module's outputs remembered per distinct input row while its weights stay the same.

Rollouts run the policy without gradients on inputs that repeat: LetterWorld's fixed map has
one image per agent position, and an episode keeps its reach-avoid sequence for many steps.
``RowCache`` computes each distinct row once per weight version (the parameters' in-place
version counters tell when an optimiser step or ``load_state_dict`` changed them).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch
from torch import nn

__all__ = ["RowCache"]


class RowCache:
    """Outputs of ``module`` keyed by each input row's bytes; at most ``max_rows`` kept."""

    def __init__(self, module: Callable[[torch.Tensor], torch.Tensor],
                 params: Sequence[nn.Parameter], max_rows: int) -> None:
        self.module, self.params, self.max_rows = module, tuple(params), max_rows
        self.rows: dict[bytes, torch.Tensor] = {}
        self.version: tuple[int, ...] = ()
        self.lookups = self.hits = 0

    def __len__(self) -> int:
        return len(self.rows)

    def clear(self) -> None:
        """Forget every output (the counts of lookups and hits stay)."""
        self.rows = {}

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        """The module's output for each row of the CPU tensor ``x``, each distinct row computed
        once: the same values as one call on ``x``, to float rounding (smaller batches)."""
        version = tuple(p._version for p in self.params)
        if version != self.version or len(self.rows) > self.max_rows:
            self.rows, self.version = {}, version
        rows = self.rows
        keys = [row.tobytes() for row in x.reshape(x.shape[0], -1).numpy()]
        new: dict[bytes, int] = {}
        for i, key in enumerate(keys):
            if key not in rows and key not in new:
                new[key] = i
        self.lookups += len(keys)
        self.hits += len(keys) - len(new)
        if new:
            out = self.module(x[torch.tensor(list(new.values()))])
            rows.update(zip(new, out))
        return torch.stack([rows[key] for key in keys])
