"""Stable-Baselines3 interop: the project's LTL modules as an SB3 features extractor.

Wrap a Taskable env in ``TokenTaskObservation`` (the task as padded prefix tokens, a
``MultiDiscrete`` that SB3 accepts) and train with ``MultiInputPolicy``::

    env = TokenTaskObservation(gym.make("ltlrl/LTLBootcamp-v0"))
    model = stable_baselines3.PPO("MultiInputPolicy", env, policy_kwargs=policy_kwargs(env))

``LTLFeaturesExtractor`` decodes the tokens back into formulas and runs the R-GCN (``"gnn"``)
or the GRU/LSTM encoder on them, beside the env module this project picks for ``"obs"`` (a
conv net for HWC images, an MLP for flat vectors, nothing when absent). Needs the ``sb3`` extra
(``pip install ltl2action[sb3]``); nothing else in ltlrl imports this module.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from ltlcore.formula import Formula

from ..envs.spaces import TaskVocabulary, tokens_to_formula
from ..errors import UserError
from .encoders import FormulaEncoder, build_encoder
from .env_modules import build_env_module
from .vocabulary import Vocabulary

try:
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
except ImportError as exc:  # pragma: no cover - depends on the installed extras
    raise ImportError("ltlrl.agents.sb3 needs Stable-Baselines3: pip install "
                      "'ltl2action[sb3]'") from exc

__all__ = ["LTLFeaturesExtractor", "policy_kwargs"]


def _token_space(space: gym.spaces.Dict) -> gym.spaces.MultiDiscrete:
    """The ``"task"`` entry of a ``TokenTaskObservation`` env, checked."""
    task = space.spaces.get("task") if isinstance(space, gym.spaces.Dict) else None
    if not isinstance(task, gym.spaces.MultiDiscrete) or len(set(task.nvec.tolist())) != 1:
        raise UserError(f"LTLFeaturesExtractor needs a Dict observation whose 'task' is the "
                        f"MultiDiscrete of TokenTaskObservation, got {space!r}")
    return task


class LTLFeaturesExtractor(BaseFeaturesExtractor):
    """SB3 features: [env module("obs"); LTL module(task)] for ``TokenTaskObservation`` envs."""

    def __init__(self, observation_space: gym.spaces.Dict, propositions: Sequence[str],
                 encoder: str = "gnn", nesting: str = "left",
                 encoder_options: dict[str, Any] | None = None) -> None:
        task = _token_space(observation_space)
        self.max_len, width = len(task.nvec), int(task.nvec[0])
        tokens = TaskVocabulary(propositions, nesting)
        if len(tokens) != width:
            raise UserError(f"{len(propositions)} propositions give {len(tokens)} token ids, "
                            f"but the task space has {width}: pass the env's propositions")
        env_space = observation_space.spaces.get("obs")
        env_module = build_env_module("auto", env_space)
        ltl_module = build_encoder(encoder, Vocabulary(tuple(propositions), nesting=nesting),
                                   **(encoder_options or {}))
        super().__init__(observation_space, env_module.output_dim + ltl_module.output_dim)
        self.tokens, self.width = tokens, width
        self.env_module, self.ltl_module = env_module, ltl_module
        self._decoded: dict[bytes, Formula] = {}

    def formulas(self, one_hot: torch.Tensor) -> list[Formula]:
        """The batch's tasks from SB3's one-hot ``MultiDiscrete`` tokens (B, L x V)."""
        ids = one_hot.reshape(len(one_hot), self.max_len, self.width).argmax(-1)
        out = []
        for row in ids.cpu().numpy().astype(np.int64):
            key = row.tobytes()
            formula = self._decoded.get(key)
            if formula is None:
                formula = self._decoded[key] = tokens_to_formula(row, self.tokens)
            out.append(formula)
        return out

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        formulas = self.formulas(observations["task"])
        module: FormulaEncoder = self.ltl_module
        task = module(formulas) if torch.is_grad_enabled() else module.embed_formulas(formulas)
        if "obs" not in observations:
            return task
        return torch.cat([self.env_module(observations["obs"].float()), task], dim=1)


def policy_kwargs(env: gym.Env, encoder: str = "gnn", **extractor: Any) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` that put ``LTLFeaturesExtractor`` over ``env``'s propositions."""
    propositions = env.get_wrapper_attr("propositions")
    return {"features_extractor_class": LTLFeaturesExtractor,
            "features_extractor_kwargs": {"propositions": tuple(propositions),
                                          "encoder": encoder, **extractor}}
