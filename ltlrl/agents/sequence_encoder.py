"""The reach-avoid sequence encoder of the ``seq`` agent (DeepLTL's idea, written here).

Each step's reach and avoid sets go through one DeepSets network (``SetEncoder``: a per-letter
embedding, summed over the set's letters, then an MLP), so that a set's embedding does not
depend on the order of its letters; the step's vector is both set embeddings with its ε and
loop flags, and a GRU reads the steps from the last to the first, so that the step to do now
is what it read last. Input: the ``SequenceLayout`` arrays of ``ltlrl.envs.sequence``.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn.utils.rnn import pack_padded_sequence

from ..envs.sequence import FLAGS

__all__ = ["SetEncoder", "ReachAvoidEncoder"]


class SetEncoder(nn.Module):
    """DeepSets: ``rho(sum_i mask_i * phi(x_i))``, invariant to the order of the elements."""

    def __init__(self, element_dim: int, hidden: int) -> None:
        super().__init__()
        self.phi = nn.Sequential(nn.Linear(element_dim, hidden), nn.ReLU(),
                                 nn.Linear(hidden, hidden))
        self.rho = nn.Sequential(nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU())
        self.output_dim = hidden

    def init_as_embedding(self) -> None:
        """Draw ``phi``'s first layer N(0, 1) per entry and zero its bias: over one-hot
        elements each column is then an element's vector as an ``nn.Embedding`` starts it."""
        first = self.phi[0]
        assert isinstance(first, nn.Linear)
        with torch.no_grad():
            first.weight.normal_(0.0, 1.0)
            first.bias.zero_()

    def forward(self, elements: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """``elements`` (..., K, D) with ``mask`` (..., K) of the members -> (..., hidden)."""
        return self.rho((self.phi(elements) * mask.unsqueeze(-1)).sum(dim=-2))

    def of_slots(self, mask: torch.Tensor) -> torch.Tensor:
        """The embedding of sets given as masks (..., K) over K fixed letters (one-hot ones):
        each letter's ``phi`` is computed once."""
        eye = torch.eye(mask.shape[-1], device=mask.device, dtype=mask.dtype)
        return self.rho(mask @ self.phi(eye))


class ReachAvoidEncoder(nn.Module):
    """Sequences ``(N, L, 2K + 3)`` -> embeddings ``(N, hidden)``."""

    def __init__(self, slots: int, set_hidden: int = 32, hidden: int = 64) -> None:
        super().__init__()
        self.slots = slots
        self.sets = SetEncoder(slots, set_hidden)
        self.step_input = nn.Linear(2 * set_hidden + 2, hidden)
        self.gru = nn.GRU(hidden, hidden, batch_first=True)
        self.output_dim = hidden

    def forward(self, seq: torch.Tensor) -> torch.Tensor:
        """The embedding of each row's sequence (invalid rows are padding)."""
        if seq.dim() != 3 or seq.shape[-1] != 2 * self.slots + FLAGS:
            raise ValueError(f"sequences must have shape (N, L, {2 * self.slots + FLAGS}), "
                             f"got {tuple(seq.shape)}")
        k = self.slots
        reach, avoid, flags = seq[..., :k], seq[..., k:2 * k], seq[..., 2 * k:]
        valid = flags[..., 2]
        steps = torch.cat([self.sets.of_slots(reach), self.sets.of_slots(avoid),
                           flags[..., :2]], dim=-1)
        x = torch.relu(self.step_input(steps)) * valid.unsqueeze(-1)
        lengths = valid.sum(dim=1).long().clamp(min=1)
        # read back to front: reverse each row's valid steps
        n, length = valid.shape
        idx = (lengths.unsqueeze(1) - 1 - torch.arange(length, device=seq.device)).clamp(min=0)
        backwards = x.gather(1, idx.unsqueeze(-1).expand(-1, -1, x.shape[-1]))
        packed = pack_padded_sequence(backwards, lengths.cpu(), batch_first=True,
                                      enforce_sorted=False)
        _, h = self.gru(packed)
        return h[-1].reshape(n, -1)
