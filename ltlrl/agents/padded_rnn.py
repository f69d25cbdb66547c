"""A multi-layer bidirectional GRU/LSTM over right-padded batches, equal to the packed one.

``torch.nn.GRU``/``LSTM`` over packed sequences runs a per-time-step ATen loop with unfused
autograd on CPU, which dominated PPO updates of the sequence encoders. Here the same network
(the same ``nn.GRU``/``nn.LSTM`` parameter tensors, so state dicts do not change) is computed
layer by layer over right-padded, time-major batches:

* the reverse direction reads each sequence reversed *within its own length* (an index gather),
  so both directions run forward in time over right padding;
* a unidirectional RNN's outputs at valid positions never depend on the right padding, and only
  valid positions are read (layer l+1's input at position t is [forward_t; reverse_t], the final
  states are the outputs at position length-1), so the result equals the packed bidirectional RNN;
* GRU: both directions of a layer run in one Python loop of batched (direction-stacked) ops, with
  a hand-written backward pass (PyTorch has no fused CPU GRU kernel); LSTM: the fused oneDNN
  (mkldnn) kernel via ``torch._VF.lstm``, one call per layer and direction.
"""

from __future__ import annotations

import torch
from torch import nn


class _GRULayer(torch.autograd.Function):
    """One GRU layer for D stacked directions over time-major padded input, zero initial state.

    x: (D, L, B, F); w_ih: (D, 3H, F); w_hh: (D, 3H, H); b_ih, b_hh: (D, 3H) -> (D, L, B, H).
    Gate order and equations are ``torch.nn.GRU``'s: r, z, n with n = tanh(W_in x + b_in +
    r * (W_hn h + b_hn)) and h' = (1 - z) n + z h. The per-step loops only do what depends on
    the recurrence; input projections and weight gradients are one batched matmul each.
    """

    @staticmethod
    def forward(ctx, x, w_ih, w_hh, b_ih, b_hh):  # type: ignore[override]
        d, steps, batch, f = x.shape
        hid = w_hh.shape[2]
        # b_hh's r, z parts are added to gi's as they are, so they are folded into gi; its n part
        # sits inside r * (W_hn h + b_hn) and is added at each step
        bias = torch.cat([b_ih[:, : 2 * hid] + b_hh[:, : 2 * hid], b_ih[:, 2 * hid:]], dim=1)
        gi = torch.baddbmm(bias[:, None, :], x.reshape(d, steps * batch, f), w_ih.transpose(1, 2))
        gi = gi.view(d, steps, batch, 3 * hid)
        gh = x.new_empty(d, steps, batch, 3 * hid)
        rz = x.new_empty(d, steps, batch, 2 * hid)
        n = x.new_empty(d, steps, batch, hid)
        hs = x.new_empty(d, steps, batch, hid)
        w_hh_t = w_hh.transpose(1, 2).contiguous()
        b_hn = b_hh[:, None, 2 * hid:]
        gi_rz, gi_n = gi[..., : 2 * hid].unbind(1), gi[..., 2 * hid:].unbind(1)
        gh_t, gh_rz, gh_n = gh.unbind(1), gh[..., : 2 * hid].unbind(1), gh[..., 2 * hid:].unbind(1)
        rz_t, r, z = rz.unbind(1), rz[..., :hid].unbind(1), rz[..., hid:].unbind(1)
        n_t, hs_t = n.unbind(1), hs.unbind(1)
        h = x.new_zeros(d, batch, hid)
        for t in range(steps):
            torch.bmm(h, w_hh_t, out=gh_t[t])
            gh_n[t].add_(b_hn)
            torch.add(gi_rz[t], gh_rz[t], out=rz_t[t]).sigmoid_()
            torch.addcmul(gi_n[t], r[t], gh_n[t], out=n_t[t]).tanh_()
            h = torch.addcmul(n_t[t], z[t], h - n_t[t], out=hs_t[t])
        ctx.save_for_backward(x, w_ih, w_hh, gh, rz, n, hs)
        return hs

    @staticmethod
    def backward(ctx, grad_hs):  # type: ignore[override]
        x, w_ih, w_hh, gh, rz, n, hs = ctx.saved_tensors
        d, steps, batch, f = x.shape
        hid = w_hh.shape[2]
        r, z = rz[..., :hid], rz[..., hid:]
        h_prev = torch.cat([hs.new_zeros(d, 1, batch, hid), hs[:, :-1]], dim=1)
        # per-step factors that do not depend on the incoming gradient, for all steps at once
        dn_factor = ((1 - z) * (1 - n * n)).unbind(1)
        dz_factor = ((h_prev - n) * z * (1 - z)).unbind(1)
        dr_factor = (gh[..., 2 * hid:] * r * (1 - r)).unbind(1)
        dgh = torch.empty_like(gh)  # gradient w.r.t. W_hh h + b_hh (= W_ih x + b_ih for r, z)
        dgi_n = torch.empty_like(n)  # gradient w.r.t. the n part of W_ih x + b_ih
        dgh_t, dgh_r = dgh.unbind(1), dgh[..., :hid].unbind(1)
        dgh_z, dgh_n = dgh[..., hid: 2 * hid].unbind(1), dgh[..., 2 * hid:].unbind(1)
        dgi_n_t, r_t, z_t, g_t = dgi_n.unbind(1), r.unbind(1), z.unbind(1), grad_hs.unbind(1)
        dh = hs.new_zeros(d, batch, hid)
        for t in reversed(range(steps)):
            dh = dh + g_t[t]
            torch.mul(dh, dn_factor[t], out=dgi_n_t[t])
            torch.mul(dh, dz_factor[t], out=dgh_z[t])
            torch.mul(dgi_n_t[t], dr_factor[t], out=dgh_r[t])
            torch.mul(dgi_n_t[t], r_t[t], out=dgh_n[t])
            dh = torch.addcmul(torch.bmm(dgh_t[t], w_hh), dh, z_t[t])
        flat_gh = dgh.view(d, steps * batch, 3 * hid)
        flat_gi = torch.cat([flat_gh[..., : 2 * hid], dgi_n.view(d, steps * batch, hid)], dim=-1)
        grad_x = (torch.bmm(flat_gi, w_ih).view(d, steps, batch, f)
                  if ctx.needs_input_grad[0] else None)
        grad_w_ih = torch.bmm(flat_gi.transpose(1, 2), x.reshape(d, steps * batch, f))
        grad_w_hh = torch.bmm(flat_gh.transpose(1, 2), h_prev.view(d, steps * batch, hid))
        return grad_x, grad_w_ih, grad_w_hh, flat_gi.sum(dim=1), flat_gh.sum(dim=1)


def _layer_params(rnn: nn.RNNBase, layer: int) -> list[list[torch.Tensor]]:
    """[w_ih, w_hh, b_ih, b_hh] of each direction of ``layer`` (forward first)."""
    out = []
    for suffix in ("", "_reverse"):
        out.append([getattr(rnn, f"{name}_l{layer}{suffix}")
                    for name in ("weight_ih", "weight_hh", "bias_ih", "bias_hh")])
    return out


def _run_layer(rnn: nn.RNNBase, layer: int, x: torch.Tensor) -> torch.Tensor:
    """Both directions of one layer: x (2, L, B, F) time-major -> outputs (2, L, B, H)."""
    params = _layer_params(rnn, layer)
    if isinstance(rnn, nn.GRU):
        stacked = [torch.stack(ws) for ws in zip(*params)]
        return _GRULayer.apply(x, *stacked)
    hid = rnn.hidden_size
    zeros = x.new_zeros(1, x.shape[2], hid)
    outs = [torch._VF.lstm(x[i], (zeros, zeros), params[i], True, 1, 0.0, rnn.training,
                           False, False)[0] for i in range(2)]
    return torch.stack(outs)


def bidirectional_final_states(rnn: nn.RNNBase, x: torch.Tensor,
                               lengths: torch.Tensor) -> torch.Tensor:
    """Last layer's final hidden states [forward; reverse] of ``rnn`` over padded sequences.

    ``rnn``: a bidirectional, bias-having ``nn.GRU`` or ``nn.LSTM``; ``x``: (B, L, F) right-padded
    batch; ``lengths``: (B,) valid lengths (>= 1). Returns (B, 2H), equal to the packed RNN's
    ``h_n`` of the last layer, both directions concatenated.
    """
    batch, steps, _ = x.shape
    lengths = lengths.to(x.device)
    t = torch.arange(steps, device=x.device)[:, None]
    # time-major flat row of (position t, sequence b) and of its mirror within the sequence
    rev_t = torch.where(t < lengths[None, :], lengths[None, :] - 1 - t, t)
    col = torch.arange(batch, device=x.device)[None, :]
    rev_rows = (rev_t * batch + col).reshape(-1)
    seq = x.transpose(0, 1).reshape(steps * batch, -1)  # (L*B, F), original order
    for layer in range(rnn.num_layers):
        inp = torch.stack([seq, seq.index_select(0, rev_rows)]).view(2, steps, batch, -1)
        out = _run_layer(rnn, layer, inp).reshape(2, steps * batch, -1)
        if layer + 1 < rnn.num_layers:
            seq = torch.cat([out[0], out[1].index_select(0, rev_rows)], dim=1)
    last_rows = (lengths - 1) * batch + torch.arange(batch, device=x.device)
    final = out.index_select(1, last_rows)  # (2, B, H)
    return torch.cat([final[0], final[1]], dim=1)


def bidirectional_outputs(rnn: nn.RNNBase, x: torch.Tensor) -> torch.Tensor:
    """The last layer's outputs (B, L, 2H) of ``rnn`` over full-length sequences: equal to
    ``rnn(x)[0]`` for a ``batch_first`` bidirectional GRU/LSTM, computed with the same layer
    kernels as above (no per-sequence lengths: padding is read like any token)."""
    seq = x.transpose(0, 1)  # (L, B, F)
    for layer in range(rnn.num_layers):
        out = _run_layer(rnn, layer, torch.stack([seq, seq.flip(0)]))  # (2, L, B, H)
        seq = torch.cat([out[0], out[1].flip(0)], dim=2)
    return seq.transpose(0, 1)
