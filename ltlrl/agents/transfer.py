"""Saving and loading the LTL module alone (pretraining transfer, Section 4.2), and whole models.

``save_ltl_module(model, path)`` writes the LTL module's weights with its architecture and
vocabulary; ``load_ltl_module(model, path, freeze=...)`` puts them into another model's LTL
module, changing nothing else, after checking that they fit. A misfit is refused with a
:class:`TransferError` naming every difference. One-hot vocabularies must be identical (a
one-hot position means a token); with random proposition encodings only the encoding
(dimension, seed) must agree, since the weights never see the proposition set (Appendix C.1).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch
from torch import nn

from ..atomic_write import atomic_output
from ..errors import RunFileError, UserError, brief
from ..runformat import file_format, note_migrated, stamp
from .encoders import FormulaEncoder, build_encoder, count_parameters
from .model import ActorCritic, ModelConfig
from .vocabulary import Vocabulary

LTL_FORMAT = "ltl2action/ltl-module/v1"
MODEL_FORMAT = "ltl2action/model/v1"


class TransferError(UserError):
    """A saved module does not fit the target (the message lists what differs)."""


class TransferFileError(RunFileError, TransferError):
    """A saved module or model file is missing, damaged or of another kind."""


def _atomic_save(payload: dict, path: str | os.PathLike) -> Path:
    with atomic_output(path) as tmp:
        torch.save(payload, tmp)
    return Path(path)


def _load(path: str | os.PathLike, fmt: str) -> dict:
    """A saved module/model payload of kind ``fmt``, its run format checked (older: a note)."""
    path = Path(path)
    if not path.is_file():
        raise TransferFileError(path, "no such file")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # pickle/zip errors: say which file and what it should have been
        raise TransferFileError(path, f"not a readable {fmt} file, corrupt or truncated "
                                 f"({brief(exc)})") from None
    if not isinstance(payload, dict) or payload.get("format") != fmt:
        found = payload.get("format") if isinstance(payload, dict) else type(payload).__name__
        raise TransferFileError(path, f"not a {fmt} file (format: {found!r})")
    note_migrated(path, [(path.name, file_format(path, payload))])
    missing = [k for k in ("state_dict",) if k not in payload]
    if missing:
        raise TransferFileError(path, f"incomplete {fmt} file: lacks {missing}")
    return payload


def ltl_module_of(target: ActorCritic | FormulaEncoder) -> FormulaEncoder:
    """The formula encoder of a model (or the encoder itself); refuses models without one."""
    module = target.ltl_module if isinstance(target, ActorCritic) else target
    if not isinstance(module, FormulaEncoder):
        kind = "none" if module is None else getattr(module, "kind", type(module).__name__)
        raise TransferError(f"the model's LTL module ({kind}) has no trainable formula encoder; "
                            "only 'gnn', 'gru' and 'lstm' modules can be transferred")
    return module


def save_ltl_module(target: ActorCritic | FormulaEncoder, path: str | os.PathLike) -> Path:
    """Write the LTL module's weights, architecture and vocabulary to ``path`` (atomically)."""
    module = ltl_module_of(target)
    payload = {
        "format": LTL_FORMAT,
        **stamp(),
        "hyperparameters": module.hyperparameters(),
        "vocabulary": module.vocab.describe(),
        "num_parameters": count_parameters(module),
        "state_dict": {k: v.detach().cpu() for k, v in module.state_dict().items()},
    }
    return _atomic_save(payload, path)


# What files written before a field existed meant by its absence.
LEGACY_MODEL_FIELDS = {"nesting": "right", "token_set": "ltlcore"}


def _vocabulary_differences(saved: dict, target: dict) -> list[str]:
    diffs = []
    saved_nesting = saved.get("nesting", LEGACY_MODEL_FIELDS["nesting"])
    if saved_nesting != target["nesting"]:
        diffs.append(f"n-ary nesting: saved {saved_nesting!r}, target {target['nesting']!r} "
                     f"(train with --model nesting={saved_nesting} to use this module)")
    saved_set = saved.get("token_set", LEGACY_MODEL_FIELDS["token_set"])
    if saved_set != target["token_set"]:
        diffs.append(f"token features: saved {saved_set!r}, target {target['token_set']!r} "
                     f"(train with --model token_set={saved_set} to use this module)")
    if saved["encoding"] != target["encoding"]:
        return [f"proposition encoding: saved {saved['encoding']!r}, target {target['encoding']!r}"]
    if saved["encoding"] == "onehot":
        if saved["propositions"] != target["propositions"]:
            diffs.append(
                f"propositions: saved {saved['propositions']}, "
                f"target {target['propositions']} (one-hot vocabularies must be identical)"
            )
        elif saved["tokens"] != target["tokens"]:
            diffs.append(f"tokens: saved {saved['tokens']}, target {target['tokens']}")
    else:
        for key in ("random_dim", "seed"):
            if saved[key] != target[key]:
                diffs.append(f"random encoding {key}: saved {saved[key]}, target {target[key]}")
    if not diffs and saved["feature_dim"] != target["feature_dim"]:
        diffs.append(f"feature_dim: saved {saved['feature_dim']}, target {target['feature_dim']}")
    return diffs


def _differences(payload: dict, module: FormulaEncoder) -> list[str]:
    diffs = []
    saved_hp, target_hp = payload["hyperparameters"], module.hyperparameters()
    for key in sorted(set(saved_hp) | set(target_hp)):
        if saved_hp.get(key) != target_hp.get(key):
            diffs.append(f"{key}: saved {saved_hp.get(key)!r}, target {target_hp.get(key)!r}")
    diffs += _vocabulary_differences(payload["vocabulary"], module.vocab.describe())
    if diffs:
        return diffs
    own = module.state_dict()
    saved_sd = payload["state_dict"]
    for key in sorted(set(own) | set(saved_sd)):
        if key not in own or key not in saved_sd:
            diffs.append(
                f"weight {key!r} only in the {'saved' if key in saved_sd else 'target'} module"
            )
        elif tuple(own[key].shape) != tuple(saved_sd[key].shape):
            diffs.append(f"weight {key!r}: saved shape {tuple(saved_sd[key].shape)}, "
                         f"target {tuple(own[key].shape)}")
    return diffs


def load_ltl_module(
    target: ActorCritic | FormulaEncoder, path: str | os.PathLike, freeze: bool = False,
    columns: Mapping[str, str] | None = None,
) -> FormulaEncoder:
    """Load a saved LTL module into ``target``'s LTL module (only); optionally freeze it.

    ``columns`` maps target tokens to the saved tokens whose input columns they read (the
    others read their own): a module moves to other propositions (:func:`remap_columns`)."""
    module = ltl_module_of(target)
    payload = _load(path, LTL_FORMAT)
    if columns is not None:
        payload = remap_columns(payload, module, columns, path)
    diffs = _differences(payload, module)
    if diffs:
        raise TransferError(f"pretrained LTL module {path} does not fit this model: "
                            + "; ".join(diffs))
    module.load_state_dict(payload["state_dict"])
    set_frozen(module, freeze)
    module.clear_cache()
    return module


def _one_hot_columns(vocab: Vocabulary) -> dict[str, int]:
    """Each token's column in a one-hot feature matrix."""
    feats = vocab.feature_matrix()
    return {t: int(feats[i].argmax()) for i, t in enumerate(vocab.tokens) if feats[i].any()}


def _saved_vocabulary(saved: Mapping[str, Any]) -> Vocabulary:
    return Vocabulary(saved["propositions"], encoding=saved["encoding"],
                      random_dim=saved.get("random_dim") or 3, seed=saved.get("seed") or 0,
                      nesting=saved.get("nesting", LEGACY_MODEL_FIELDS["nesting"]),
                      token_set=saved.get("token_set", LEGACY_MODEL_FIELDS["token_set"]))


def remap_columns(payload: dict, module: FormulaEncoder, columns: Mapping[str, str],
                  path: str | os.PathLike = "the module") -> dict:
    """``payload`` rewritten for ``module``'s vocabulary: the input layer's column of each
    target token is the saved column of ``columns.get(token, token)``. This moves an R-GCN
    pretrained over other propositions, e.g. as the authors' sorted one-hot columns did
    (docs/fidelity.md); only one-hot features entering through a learned input layer remap."""
    saved, target = payload["vocabulary"], module.vocab
    if saved["encoding"] != "onehot" or target.encoding != "onehot":
        raise TransferError("a column map needs one-hot token features on both sides "
                            f"(saved {saved['encoding']!r}, target {target.encoding!r})")
    weight = payload["state_dict"].get("input_layer.weight")
    if getattr(module, "input_layer", None) is None or weight is None:
        raise TransferError(f"a column map moves the R-GCN's input layer; {path} or the "
                            "target has none (only --model gnn_input=linear modules remap)")
    source = _one_hot_columns(_saved_vocabulary(saved))
    own = _one_hot_columns(target)
    unknown = sorted(set(columns) - set(own))
    if unknown:
        raise TransferError(f"column map: {unknown} are not tokens of the target "
                            f"(tokens: {', '.join(target.tokens)})")
    unread = sorted({columns.get(t, t) for t in own} - set(source))
    if unread:
        raise TransferError(f"column map: the saved module {path} has no column for "
                            f"{unread}; map the target tokens that read them to saved tokens "
                            f"(saved propositions: {', '.join(saved['propositions'])})")
    moved = weight.new_zeros(weight.shape[0], target.feature_dim)
    for token, column in own.items():
        moved[:, column] = weight[:, source[columns.get(token, token)]]
    state = {**payload["state_dict"], "input_layer.weight": moved}
    mine = target.describe()
    vocab = {**saved, **{k: mine[k] for k in ("propositions", "tokens", "feature_dim")}}
    return {**payload, "vocabulary": vocab, "state_dict": state}


def read_ltl_module(path: str | os.PathLike) -> FormulaEncoder:
    """A saved LTL module rebuilt on its own, from the architecture and vocabulary it records
    (for inspecting or embedding formulas without building an agent around it)."""
    payload = _load(path, LTL_FORMAT)
    vocab, hp = _saved_vocabulary(payload["vocabulary"]), dict(payload["hyperparameters"])
    kind = hp.pop("kind")
    if kind == "gnn":
        kwargs = {"hidden": hp["hidden"], "steps": hp["steps"], "input_mode": hp["input"],
                  "bias": hp["bias"], "output": hp["output"]}
    elif kind in ("gru", "lstm"):
        kwargs = {"hidden": hp["hidden"], "layers": hp["layers"],
                  "variant": hp.get("variant", "exact"), "embedding": hp.get("embedding", 32)}
    else:
        raise TransferFileError(path, f"records an LTL module of unknown kind {kind!r}")
    module = build_encoder(kind, vocab, **kwargs)
    diffs = _differences(payload, module)
    if diffs:
        raise TransferFileError(path, "does not describe its own weights: " + "; ".join(diffs))
    module.load_state_dict(payload["state_dict"])
    return module.eval()


def set_frozen(module: nn.Module, frozen: bool = True) -> None:
    """Stop (or restart) gradient updates of ``module``'s parameters."""
    for p in module.parameters():
        p.requires_grad_(not frozen)


def save_model(model: ActorCritic, path: str | os.PathLike, extra: dict[str, Any] | None = None
               ) -> Path:
    """Write a whole model (config, propositions, weights) to ``path`` (atomically)."""
    payload = {
        "format": MODEL_FORMAT,
        **stamp(),
        "config": model.config.to_dict(),
        "propositions": list(model.propositions),
        "state_dict": {k: v.detach().cpu() for k, v in model.state_dict().items()},
        "extra": dict(extra or {}),
    }
    return _atomic_save(payload, path)


def load_model(
    path: str | os.PathLike,
    observation_space: gym.spaces.Dict,
    action_space: gym.Space,
    propositions: Sequence[str] | None = None,
) -> ActorCritic:
    """Rebuild a model saved by ``save_model`` for the given spaces (propositions: the saved)."""
    payload = _load(path, MODEL_FORMAT)
    props = payload["propositions"] if propositions is None else list(propositions)
    model = ActorCritic(observation_space, action_space, props,
                        ModelConfig.from_dict({**LEGACY_MODEL_FIELDS, **payload["config"]}))
    try:
        model.load_state_dict(payload["state_dict"])
    except RuntimeError as exc:
        raise TransferError(f"model {path} does not fit these spaces: {exc}") from None
    return model
