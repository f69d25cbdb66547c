"""What each training speed-up that keeps the learning math saves: one process, the same model
and envs, updates alternating with the speed-up on and off.

    .venv/bin/python bench/speedups.py [--toggles env-cache grouped-heads]
                                       [--methods gnn myopic gru] [--updates 10]
                                       [--env letterworld] [--write]

Speed-ups (``TOGGLES``; "off" is named in each):

* ``env-cache``: rollouts remember the env module's output per distinct observation while the
  weights stay the same (``ActorCritic._remembered``); off: each batch's distinct observations
  go through the module once, nothing kept between calls (what updates do).
* ``grouped-heads``: the actor's and critic's first layers run their env columns once per
  distinct observation of a minibatch (``model._head``); off: over the concatenated features
  of every row.
* ``grouped-memory``: the recurrent baselines' memory cell runs its input part once per
  distinct observation (``model._lstm_step``, ``_gru_step``); off: ``nn.LSTMCell`` over every
  row. Only ``gru-noprog`` and ``no-ltl`` have a memory.
* ``cache-probe``: a rollout cache that found no repeat in its first ``ENV_CACHE_PROBE``
  lookups is given up (ZoneEnv's continuous observations); off: it is kept looking up and
  storing every observation. Measure it with ``--env zones``.
* ``box-check``: an in-bounds float array of a 1-D Box's dtype and shape passes
  ``TaskableEnv`` without ``Box.contains`` (``_inside_box``); off: every action goes through
  ``Box.contains``. Measure it with ``--env zones``.
* ``gathered-rgcn``: each R-GCN step gathers every node's neighbour states side by side and
  multiplies once by the stacked W_r (``RGCNEncoder.encode_union``); off: every node times all
  four W_r, then the messages gathered and summed. Only ``gnn`` (and ``gnn-pre``) has one.
* ``sequence-cache``: rollouts remember the ``seq`` agent's embedding of each distinct
  reach-avoid sequence while the weights stay the same (``ActorCritic._sequence_cache``); off:
  each batch's distinct sequences are encoded once, nothing kept between calls. Only ``seq``.

Times are this process's CPU seconds, which vary less than wall-clock time when other work
shares the machine; the first two updates are a warm-up. ``--write`` puts the tables in
docs/performance.md (section ``speedups``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import Bench  # noqa: E402
from report import publish  # noqa: E402

from ltlrl.agents import model as model_module  # noqa: E402


@contextlib.contextmanager
def _patched(owner: object, name: str, value: object) -> Iterator[None]:
    original = getattr(owner, name)
    setattr(owner, name, value)
    try:
        yield
    finally:
        setattr(owner, name, original)


def _env_cache_off() -> contextlib.AbstractContextManager:
    return _patched(model_module.ActorCritic, "_remembered", model_module.ActorCritic._grouped)


def _grouped_heads_off() -> contextlib.AbstractContextManager:
    head = model_module._head
    return _patched(model_module, "_head", lambda mlp, env, rows, task:
                    head(mlp, model_module._gather(env, rows), None, task))


@contextlib.contextmanager
def _grouped_memory_off() -> Iterator[None]:
    gather = model_module._gather
    with _patched(model_module, "_lstm_step", lambda cell, x, rows, h, c:
                  cell(gather(x, rows), (h, c))), \
            _patched(model_module, "_gru_step", lambda cell, x, rows, h: cell(gather(x, rows), h)):
        yield


def _messages_then_gather(self, graph):
    """The R-GCN step before 2026-12-18: every node times all four W_r, then each node's four
    messages gathered and summed (the same sums as ``RGCNEncoder.encode_union``)."""
    import torch

    n, h = graph.num_nodes, self.hidden
    x0 = self.node_inputs(graph.tokens)
    x0 = torch.cat([x0, x0.new_zeros(1, h)])
    w_state = self.weight[:, :h, :].permute(1, 0, 2).reshape(h, 4 * h)
    const = x0 @ self.weight[:, h:, :].permute(1, 0, 2).reshape(h, 4 * h)
    sentinel = graph.tokens.new_full((1,), n)
    kids = [torch.cat([k, sentinel]) for k in (graph.unary, graph.left, graph.right)]
    rows = torch.stack([torch.arange(n + 1) * 4, kids[0] * 4 + 1, kids[1] * 4 + 2,
                        kids[2] * 4 + 3], dim=1).reshape(-1)
    bias = None if self.bias is None else torch.cat([self.bias.expand(n, h), x0.new_zeros(1, h)])
    x = x0
    for _ in range(self.steps):
        m = torch.addmm(const, x, w_state).view(4 * (n + 1), h)
        total = m.index_select(0, rows).view(n + 1, 4, h).sum(dim=1)
        x = torch.tanh(total if bias is None else total + bias)
    return x[graph.roots]


def _gathered_rgcn_off() -> contextlib.AbstractContextManager:
    from ltlrl.agents.encoders import RGCNEncoder

    return _patched(RGCNEncoder, "encode_union", _messages_then_gather)


def _cache_probe_off() -> contextlib.AbstractContextManager:
    return _patched(model_module, "ENV_CACHE_PROBE", sys.maxsize)


def _box_check_off() -> contextlib.AbstractContextManager:
    from ltlrl.envs.taskable import TaskableEnv

    return _patched(TaskableEnv, "_inside_box", lambda self, action: False)


@contextlib.contextmanager
def _sequence_cache_off() -> Iterator[None]:
    real = model_module.ActorCritic._task_embedding

    def uncached(self, obs, batch):
        kept, self._sequence_cache = self._sequence_cache, None
        try:
            return real(self, obs, batch)
        finally:
            self._sequence_cache = kept

    with _patched(model_module.ActorCritic, "_task_embedding", uncached):
        yield


TOGGLES: dict[str, Callable[[], contextlib.AbstractContextManager]] = {
    "env-cache": _env_cache_off, "grouped-heads": _grouped_heads_off,
    "grouped-memory": _grouped_memory_off, "gathered-rgcn": _gathered_rgcn_off,
    "cache-probe": _cache_probe_off, "box-check": _box_check_off,
    "sequence-cache": _sequence_cache_off}


def compare(method: str, toggle: str, updates: int, env: str = "letterworld"
            ) -> dict[str, float]:
    """CPU seconds of rollouts and of whole updates, with the speed-up on and off."""
    bench = Bench.build(method, out="/tmp/bench-speedups", env=env)
    cpu = {(on, part): 0.0 for on in (True, False) for part in ("rollout", "cycle")}
    try:
        for i in range(updates + 2):
            on = i % 2 == 0
            with contextlib.nullcontext() if on else TOGGLES[toggle]():
                rollout, update = bench.cycle(clock=time.process_time)
            if i >= 2:
                cpu[(on, "rollout")] += rollout
                cpu[(on, "cycle")] += rollout + update
    finally:
        bench.close()
    frames = bench.frames_per_update * updates / 2
    return {"rollout": cpu[(False, "rollout")] / cpu[(True, "rollout")],
            "cycle": cpu[(False, "cycle")] / cpu[(True, "cycle")],
            "fps_on": frames / cpu[(True, "cycle")], "fps_off": frames / cpu[(False, "cycle")]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--toggles", nargs="+", choices=sorted(TOGGLES), default=list(TOGGLES))
    parser.add_argument("--methods", nargs="+", default=["gnn", "myopic", "gru"])
    parser.add_argument("--updates", type=int, default=10, help="measured updates (even)")
    parser.add_argument("--env", choices=["letterworld", "zones"], default="letterworld")
    parser.add_argument("--write", action="store_true", help="update docs/performance.md")
    args = parser.parse_args(argv)
    rows = [(t, m, compare(m, t, args.updates, args.env))
            for t in args.toggles for m in args.methods]
    world = {"letterworld": "LetterWorld", "zones": "ZoneEnv"}[args.env]
    flag = "" if args.env == "letterworld" else f" --env {args.env}"
    text = "\n".join([
        f"{world} Avoidance, paper presets, {args.updates} updates alternating with the "
        f"speed-up on and off after 2 warm-up ones, one torch thread; load average "
        f"{os.getloadavg()[0]:.1f} at the end. Command: `.venv/bin/python bench/speedups.py "
        f"--toggles {' '.join(args.toggles)} --methods {' '.join(args.methods)} --updates "
        f"{args.updates}{flag}`.", "",
        "| speed-up | method | frames/CPU-s off | on | rollout speed-up | whole update speed-up |",
        "|---|---|---:|---:|---:|---:|"] + [
        f"| {t} | {m} | {r['fps_off']:,.0f} | {r['fps_on']:,.0f} | {r['rollout']:.2f}x | "
        f"{r['cycle']:.2f}x |" for t, m, r in rows])
    publish("speedups", "Speed-ups, one at a time", text, args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
