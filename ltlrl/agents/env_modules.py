"""Env modules (Appendix B.2): observation -> feature vector, chosen by the observation space.

* ``"conv"`` (LetterWorld, Doors: HWC ``Box`` images): 3 conv layers with 16/32/64 channels,
  2x2 kernels, stride 1, ReLU, flattened.
* ``"mlp"`` (ZoneEnv: flat ``Box``): 2 fully-connected layers, ReLU; [128, 64] as the authors'
  code had it (the paper's text says [128, 128]; ``mlp_hidden`` chooses).
* ``"none"`` (LTLBootcamp: no env observation): output width 0.
* ``"package.module:function"``: your own, ``function(observation_space)`` returning an
  ``nn.Module`` with an ``output_dim`` attribute (its features' width), imported by name so that
  a saved run rebuilds it.

With random proposition encodings (Appendix C.1) the conv module first replaces the image's
first P channels (channel i = proposition i) by their P x d projection with the same fixed unit
vectors used in the formulas, keeping the remaining channels (the agent) as they are.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from ..errors import UserError

ENV_MODULES = ("auto", "conv", "mlp", "none")


class EnvModule(nn.Module):
    """What the model needs of an env module: a forward pass and its output width."""

    output_dim: int


class NoEnvModule(EnvModule):
    """No env observation: a width-0 feature vector per sample."""

    output_dim = 0

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return obs.new_zeros(obs.shape[0], 0)


class ConvEnvModule(EnvModule):
    """LetterWorld's CNN over an HWC image."""

    projection: torch.Tensor | None  # a buffer when random proposition encodings are used

    def __init__(
        self,
        shape: tuple[int, int, int],
        channels: tuple[int, ...] = (16, 32, 64),
        proposition_matrix: torch.Tensor | None = None,
    ) -> None:
        super().__init__()
        height, width, depth = shape
        layers = len(channels)
        if height <= layers or width <= layers:
            raise UserError(
                f"conv env module needs images larger than {layers}x{layers} "
                f"(one pixel lost per 2x2 conv), got {height}x{width}"
            )
        if proposition_matrix is not None:
            num_props = proposition_matrix.shape[0]
            if depth < num_props:
                raise UserError(f"random proposition encoding needs >= {num_props} channels "
                                 f"(one per proposition), got {depth}")
            self.register_buffer("projection", proposition_matrix.clone(), persistent=False)
            depth = depth - num_props + proposition_matrix.shape[1]
        else:
            self.projection = None
        convs: list[nn.Module] = []
        for c_in, c_out in zip((depth, *channels[:-1]), channels):
            convs += [nn.Conv2d(c_in, c_out, kernel_size=2, stride=1), nn.ReLU()]
        self.net = nn.Sequential(*convs, nn.Flatten())
        self.output_dim = channels[-1] * (height - layers) * (width - layers)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        if self.projection is not None:
            p = self.projection.shape[0]
            obs = torch.cat([obs[..., :p] @ self.projection, obs[..., p:]], dim=-1)
        return self.net(obs.permute(0, 3, 1, 2))


class MLPEnvModule(EnvModule):
    """ZoneEnv's 2-layer MLP over a flat vector."""

    def __init__(self, input_dim: int, hidden: tuple[int, ...] = (128, 128)) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        for d_in, d_out in zip((input_dim, *hidden[:-1]), hidden):
            layers += [nn.Linear(d_in, d_out), nn.ReLU()]
        self.net = nn.Sequential(*layers)
        self.output_dim = hidden[-1] if hidden else input_dim

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs.flatten(1))


def resolve_env_module(kind: str, space: gym.Space | None) -> str:
    """Concrete module name for ``kind`` ('auto' picks by the observation space)."""
    if ":" in kind:
        return kind
    if kind not in ENV_MODULES:
        raise UserError(f"env_module must be one of {ENV_MODULES} or 'package.module:function' "
                        f"(your own), got {kind!r}")
    if space is None:
        if kind not in ("auto", "none"):
            raise UserError(f"env_module={kind!r} needs an 'obs' entry in the observation space, "
                             "which has none (e.g. LTLBootcamp); use 'none' or 'auto'")
        return "none"
    if not isinstance(space, gym.spaces.Box):
        raise UserError(f"the env observation must be a gymnasium Box, got {space!r}")
    if kind != "auto":
        return kind
    return "conv" if len(space.shape) == 3 else "mlp"


def _custom_env_module(ref: str, space: gym.Space | None) -> EnvModule:
    """``function(space)`` of ``package.module:function``, checked to be a module with a width."""
    import sys

    from ..envs.user import import_worlds
    name, _, attr = ref.partition(":")
    import_worlds(name)
    factory = getattr(sys.modules[name], attr, None)
    if not callable(factory):
        raise UserError(f"env_module {ref!r}: module {name!r} has no function {attr!r}")
    module = factory(space)
    width = getattr(module, "output_dim", None)
    if not isinstance(module, nn.Module) or not isinstance(width, int) or width < 0:
        raise UserError(f"env_module {ref!r} must return an nn.Module with an int output_dim, "
                        f"got {type(module).__name__} (output_dim {width!r})")
    return module  # type: ignore[return-value]  # an nn.Module with output_dim: what EnvModule is


def build_env_module(
    kind: str, space: gym.Space | None, proposition_matrix: torch.Tensor | None = None,
    mlp_hidden: tuple[int, ...] = (128, 64),
) -> EnvModule:
    """The env module for an observation space ('auto': HWC Box -> conv, flat Box -> mlp)."""
    kind = resolve_env_module(kind, space)
    if ":" in kind:
        return _custom_env_module(kind, space)
    if kind == "none":
        return NoEnvModule()
    assert space is not None and space.shape is not None  # resolve_env_module checked a Box
    shape = tuple(int(s) for s in space.shape)
    if kind == "conv":
        if len(shape) != 3:
            raise UserError(f"conv env module needs an HWC image space, got shape {shape}")
        height, width, depth = shape
        return ConvEnvModule((height, width, depth), proposition_matrix=proposition_matrix)
    return MLPEnvModule(int(np.prod(shape)), tuple(mlp_hidden))
