"""Config dataclasses document every field, their Literal choices match the validators, and the
train/pretrain options come from the fields."""

import argparse
import dataclasses
from typing import get_args, get_type_hints

import pytest

from ltlrl.agents import encoders, env_modules, model, vocabulary
from ltlrl.agents.model import ModelConfig
from ltlrl.commands import train as train_cmd
from ltlrl.envs.zones import ZoneParams
from ltlrl.fielddocs import field_docs
from ltlrl.training.config import PPOConfig, TrainConfig


@pytest.mark.parametrize("cls", [TrainConfig, PPOConfig, ModelConfig, ZoneParams])
def test_every_field_has_a_docstring(cls):
    docs = field_docs(cls)
    missing = [f.name for f in dataclasses.fields(cls) if not docs.get(f.name)]
    assert missing == []


def test_model_literals_are_the_validated_choices():
    hints = get_type_hints(ModelConfig)
    pairs = {"encoder": model.ENCODERS, "memory": model.MEMORIES, "heads": model.HEADS,
             "init": model.INITS, "rnn_variant": encoders.RNN_VARIANTS,
             "proposition_encoding": vocabulary.ENCODINGS, "nesting": vocabulary.NESTINGS}
    for name, allowed in pairs.items():
        assert get_args(hints[name]) == tuple(allowed), name
    # env_module is a str: a named module of ENV_MODULES or your own "package.module:function"
    assert hints["env_module"] is str and "auto" in env_modules.ENV_MODULES


def test_train_options_take_their_defaults_from_the_fields():
    parser = argparse.ArgumentParser()
    train_cmd.add_common_arguments(parser, default_frames=123)
    for name in train_cmd.TRAIN_FIELDS:
        train_cmd.add_field_option(parser, name)
    args = parser.parse_args([])
    defaults = {f.name: f.default for f in dataclasses.fields(TrainConfig)}
    for name in train_cmd.COMMON_FIELDS + train_cmd.TRAIN_FIELDS:
        if name == "frames":
            assert args.frames == 123
        elif name in ("out", "num_envs"):
            assert getattr(args, name) is None  # computed from the env and the registry
        else:
            assert getattr(args, name) == defaults[name], name
    assert parser.parse_args(["--no-progress", "--freeze-ltl"]).progress_bar is False
