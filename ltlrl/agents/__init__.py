"""Agents: vocabulary, LTL modules (R-GCN/GRU/LSTM), env modules, the actor-critic, transfer."""

from ltlcore.formula import binary_children

from .encoders import (
    FormulaEncoder,
    ProgressVectorEncoder,
    RGCNEncoder,
    SequenceEncoder,
    build_encoder,
    count_parameters,
)
from .model import ActorCritic, ModelConfig, build_model
from .policy import Actor, ActResult, EvalResult, Policy
from .transfer import (
    TransferError,
    load_ltl_module,
    load_model,
    read_ltl_module,
    save_ltl_module,
    save_model,
    set_frozen,
)
from .vocabulary import Vocabulary

__all__ = [
    "ActResult", "Actor", "ActorCritic", "EvalResult", "FormulaEncoder", "ModelConfig", "Policy",
    "ProgressVectorEncoder", "RGCNEncoder", "SequenceEncoder", "TransferError", "Vocabulary",
    "binary_children", "build_encoder", "build_model", "count_parameters",
    "load_ltl_module", "load_model", "read_ltl_module", "save_ltl_module", "save_model",
    "set_frozen",
]
