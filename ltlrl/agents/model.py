"""The actor-critic (Section 4, Appendix B.2): env module + LTL module + RL module.

``build_model(observation_space, action_space, propositions, ModelConfig(...))`` returns an
:class:`ActorCritic`. Observations are the batched dicts of the vector envs:
``{"obs": array (N, ...), "task": tuple[Formula, ...] | array (N, P)}`` ("obs" absent for
LTLBootcamp, "task" absent for the No-LTL baseline); numpy is converted to torch here.

``ActorCritic`` implements ``ltlrl.agents.policy.Policy`` (what the trainer and the evaluation
call); besides, ``forward(obs, state, done_mask)`` gives ``(dist, value, new_state)``, and
``ltl_module`` is the formula encoder (for transfer and freezing; None for No-LTL).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any, Literal, get_args

import gymnasium as gym
import numpy as np
import torch
from torch import nn
from torch.distributions import Categorical, Distribution, Independent, Normal

from ltlcore.formula import NESTINGS

from ..errors import UserError
from .encoders import (
    RNN_VARIANTS,
    FormulaEncoder,
    ProgressVectorEncoder,
    SequenceEncoder,
    build_encoder,
    count_parameters,
)
from .env_modules import build_env_module, resolve_env_module
from .policy import ActResult, EvalResult
from .row_cache import RowCache
from .sequence_encoder import ReachAvoidEncoder
from .vocabulary import ENCODINGS, TOKEN_SETS, Vocabulary

RNN_PADDINGS = ("rollout", "minibatch")
Encoder = Literal["gnn", "gru", "lstm", "none", "myopic", "sequence"]
ENCODERS: tuple[str, ...] = get_args(Encoder)
MEMORIES = ("lstm", "gru")
HEADS = ("auto", "mlp", "linear")
INITS = ("unit-rows", "torch")
SET_INITS = ("unit-rows", "embedding")
GAUSSIAN_HEADS = ("authors", "independent", "logstd", "squashed")
LOGSTD_INIT = math.log(math.log(2.0) + 1e-3)
"""log of the authors' head's std at a zero pre-activation, softplus(tanh(0)) + 1e-3 = 0.694."""


@dataclass
class ModelConfig:
    """Architecture choices; the defaults are the authors' code (Appendix B.2; docs/fidelity.md)."""

    encoder: Encoder = "gnn"
    """The LTL module: graph network, GRU or LSTM over the formula's tokens, none (No LTL), or
    the Myopic baseline's progress vector, or ``sequence``: a reach-avoid sequence encoder
    (``obs["sequence"]``, the ``seq`` method). Set by the training method."""
    recurrent: bool = False
    """A memory cell after the env module (the GRU and No-LTL baselines)."""
    memory: Literal["lstm", "gru"] = "lstm"
    """The memory cell when ``recurrent``."""
    memory_size: int | None = None
    """Width of the memory cell's state; None: the env module's output width, as the authors'
    ``LSTMCell`` had (1,024 in LetterWorld)."""
    env_module: str = "auto"
    """The env module: ``auto`` picks a conv net for images, an MLP for vectors, none without;
    or ``conv``, ``mlp``, ``none``, or your own as ``package.module:function`` (called with the
    observation space, returning an ``nn.Module`` with an ``output_dim``)."""
    heads: Literal["auto", "mlp", "linear"] = "auto"
    """Actor and critic heads: ``auto`` is linear without env observation (Bootcamp), else MLP."""
    proposition_encoding: Literal["onehot", "random"] = "onehot"
    """Token features of propositions: one-hot, or random unit vectors (Appendix C.1)."""
    random_dim: int = 3
    """Dimension of the random proposition vectors."""
    random_seed: int = 0
    """Seed of the random proposition vectors (shared with the env's projection)."""
    nesting: Literal["left", "right"] = "left"
    """How n-ary ``&``/``|`` are binarized: to the left (the authors' code, via Spot) or right."""
    token_set: Literal["ltlcore", "authors"] = "ltlcore"
    """Columns of the tokens' one-hot features: ltlcore's operators and constants (16, then the
    propositions), or the authors' 7 operators, the constants, the propositions and dummy
    entries up to 15 terminals (22 with 12 propositions). Unused columns change nothing but the
    unit-row init's scale of the R-GCN's input layer."""
    gnn_hidden: int = 32
    """Width of the graph network's node states."""
    gnn_steps: int = 8
    """Message-passing rounds of the graph network (T in Eq. 2)."""
    gnn_input: Literal["linear", "pad"] = "linear"
    """How token features become the 32-dim x^0: a linear layer, or zero padding."""
    gnn_bias: bool = True
    """A bias after the sum over edges (DGL's ``RelGraphConv``)."""
    gnn_output: bool = True
    """The root's x^T through an output ``Linear(32, 32)``."""
    rnn_hidden: int = 16
    """Hidden width of the GRU/LSTM formula encoders."""
    rnn_layers: int = 2
    """Layers of the GRU/LSTM formula encoders."""
    rnn_variant: Literal["padded-last", "exact"] = "padded-last"
    """``padded-last``: the authors' code (last padded output); ``exact``: as packed sequences."""
    rnn_embedding: int = 32
    """Token embedding width of the padded-last variant."""
    rnn_padding: Literal["rollout", "minibatch"] = "rollout"
    """padded-last, in PPO updates: pad each minibatch's formulas to the longest formula of the
    whole rollout (the authors' torch-ac preprocessed a rollout's observations at once), or of
    the minibatch. Acting always pads to the longest formula of the current step."""
    myopic_hidden: tuple[int, ...] = (64, 32)
    """Linear+tanh layers over the Myopic progress vector (empty: the vector as is)."""
    set_hidden: int = 32
    """The ``sequence`` encoder: width of the DeepSets network over reach and avoid sets."""
    sequence_hidden: int = 64
    """The ``sequence`` encoder: width of the GRU that reads the steps."""
    set_init: Literal["unit-rows", "embedding"] = "unit-rows"
    """The ``sequence`` encoder's per-letter input layer: initialised as every ``nn.Linear``
    (``init``), or, beyond the first presets, as an embedding table is: each letter's vector
    drawn N(0, 1) per entry, as DeepLTL's ``nn.Embedding`` does. Its embeddings of the 132
    "reach p, avoid q" sequences then differ about 3.5x more at the start (docs/models.md)."""
    env_mlp_hidden: tuple[int, ...] = (128, 64)
    """ZoneEnv's env module layers (the authors' code; the paper's text says 128, 128)."""
    gaussian_head: Literal["authors", "independent", "logstd", "squashed"] = "authors"
    """Continuous actions: ``authors`` is their ``PolicyNetwork`` with torch-ac's loss (mean
    2·tanh(Linear), std softplus(tanh(Linear)) + 1e-3, the entropy averaged over the action
    dimensions); ``independent`` a plain diagonal Gaussian (mean Linear, std
    softplus(Linear) + 1e-3, the joint entropy, summed over the dimensions); ``logstd`` the
    authors' head with a state-independent std, ``exp`` of one learned parameter per dimension
    that starts at the authors' initial std (0.694) and has no ceiling (docs/zones.md);
    ``squashed`` the same std with a Linear mean, the action tanh of the Gaussian sample (scaled
    to the Box) and the entropy bonus that of the squashed action, which is largest at a finite
    std (``_SquashedGaussian``)."""
    automaton_graph: bool = False
    """Beyond the paper, for infinite-horizon tasks: also encode the task's LDBA state label
    (``obs["automaton"]``, the env's ``automaton={"observe_state": True}``) with the same LTL
    module, as a second graph beside the progressed formula."""
    actor_hidden: tuple[int, ...] = (64, 64, 64)
    """Hidden layers of the actor head."""
    critic_hidden: tuple[int, ...] = (64, 64)
    """Hidden layers of the critic head."""
    init: Literal["unit-rows", "torch"] = "unit-rows"
    """Weight init: every ``nn.Linear`` re-initialised as torch-ac's code does, or torch's own."""
    cache_size: int = 100_000
    """Formula embeddings kept between steps (cleared when the weights change)."""

    def __post_init__(self) -> None:
        for name in ("actor_hidden", "critic_hidden", "myopic_hidden", "env_mlp_hidden"):
            setattr(self, name, tuple(int(h) for h in getattr(self, name)))
        _choice("encoder", self.encoder, ENCODERS)
        _choice("init", self.init, INITS)
        _choice("set_init", self.set_init, SET_INITS)
        _choice("rnn_variant", self.rnn_variant, RNN_VARIANTS)
        _choice("memory", self.memory, MEMORIES)
        _choice("heads", self.heads, HEADS)
        _choice("proposition_encoding", self.proposition_encoding, ENCODINGS)
        _choice("nesting", self.nesting, NESTINGS)
        _choice("rnn_padding", self.rnn_padding, RNN_PADDINGS)
        _choice("gaussian_head", self.gaussian_head, GAUSSIAN_HEADS)
        _choice("token_set", self.token_set, TOKEN_SETS)
        for name in ("memory_size", "random_dim", "gnn_hidden", "gnn_steps", "rnn_hidden",
                     "rnn_layers", "rnn_embedding", "cache_size", "set_hidden", "sequence_hidden"):
            value = getattr(self, name)
            if name == "memory_size" and value is None:
                continue
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise UserError(f"ModelConfig.{name} must be a positive int, got {value!r}")

    def to_dict(self) -> dict:
        """Plain-data form (for checkpoints)."""
        out = asdict(self)
        for name in ("actor_hidden", "critic_hidden", "myopic_hidden", "env_mlp_hidden"):
            out[name] = list(getattr(self, name))
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ModelConfig:
        """Inverse of ``to_dict``; unknown keys are an error naming them."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise UserError(f"unknown ModelConfig fields {unknown}; allowed: {sorted(known)}")
        return cls(**dict(data))


def _choice(name: str, value: object, allowed: Sequence[str]) -> None:
    if value not in allowed:
        raise UserError(f"ModelConfig.{name} must be one of {tuple(allowed)}, got {value!r}")


class _DimensionMeanEntropy(Independent):
    """A diagonal Gaussian as torch-ac trained it: log-probabilities summed over the action
    dimensions (the PPO ratio), the entropy bonus averaged over them."""

    def entropy(self) -> torch.Tensor:
        return self.base_dist.entropy().mean(-1)


def _log_dtanh(u: torch.Tensor) -> torch.Tensor:
    """log(1 − tanh(u)²), the log-derivative of tanh, computed stably."""
    return 2.0 * (math.log(2.0) - u - nn.functional.softplus(-2.0 * u))


class _SquashedGaussian(Independent):
    """A diagonal Gaussian over pre-squash actions ``u``, whose env action is tanh(u) (scaled
    to the Box by ``clip_actions``). ``log_prob`` is the density of tanh(u) (the Gaussian's
    minus log|d tanh/du|; the PPO ratio is the Gaussian's, the term cancels), and ``entropy``
    is the entropy of tanh(u), from one reparameterised draw per row, averaged over the action
    dimensions as the preset's is. Unlike a clipped Gaussian's, that entropy does not grow
    with the std: it is largest near uniform actions, so the bonus cannot drive the std away."""

    def log_prob(self, value: torch.Tensor) -> torch.Tensor:
        return super().log_prob(value) - _log_dtanh(value).sum(-1)

    def entropy(self) -> torch.Tensor:
        u = self.base_dist.rsample()
        return (self.base_dist.entropy() + _log_dtanh(u)).mean(-1)


ENV_CACHE_ROWS = 4096   # distinct observations whose env features one weight version keeps
ENV_CACHE_PROBE = 1024  # observations looked up before a cache that never hit is given up
SEQUENCE_CACHE_ROWS = 4096   # distinct reach-avoid sequences one weight version keeps


def unique_rows(x: torch.Tensor, max_share: float = 0.75
                ) -> tuple[torch.Tensor, torch.Tensor] | None:
    """``(first, inverse)`` with ``x[first][inverse]`` equal to ``x`` (rows compared whole), or
    None when more than ``max_share`` of the rows are distinct (or ``x`` is not on the CPU)."""
    if x.device.type != "cpu" or x.shape[0] < 2:
        return None
    flat = x.detach().reshape(x.shape[0], -1).numpy()
    _, first, inverse = np.unique(flat @ _row_hash_weights(flat.shape[1]), return_index=True,
                                  return_inverse=True)
    if len(first) > max_share * len(flat) or not np.array_equal(flat[first][inverse], flat):
        return None  # few repeats, or a hash collision / NaN: no grouping
    return torch.from_numpy(first), torch.from_numpy(inverse.reshape(-1))


@functools.lru_cache(maxsize=8)
def _row_hash_weights(width: int) -> np.ndarray:
    """Fixed random weights whose dot product with a row serves as the row's hash."""
    return np.random.default_rng(0).standard_normal(width)


def init_unit_rows(module: nn.Module) -> None:
    """Re-initialise every ``nn.Linear`` in ``module`` as the authors' code did (torch-ac's
    ``init_params``): weight rows drawn from N(0, 1) and scaled to unit L2 norm, biases zero.
    Convolutions, RNN cells, embeddings and the R-GCN's W_r keep their own initialisation."""
    for m in module.modules():
        if isinstance(m, nn.Linear):
            with torch.no_grad():
                m.weight.normal_(0.0, 1.0)
                m.weight.div_(m.weight.norm(dim=1, keepdim=True))
                if m.bias is not None:
                    m.bias.zero_()


def _mlp(d_in: int, hidden: Sequence[int], activation: type[nn.Module]
         ) -> tuple[nn.Sequential, int]:
    layers: list[nn.Module] = []
    for d_out in hidden:
        layers += [nn.Linear(d_in, d_out), activation()]
        d_in = d_out
    return nn.Sequential(*layers), d_in


def _gather(x: torch.Tensor, rows: torch.Tensor | None) -> torch.Tensor:
    """``x[rows]``, or ``x`` itself when there is no index."""
    return x if rows is None else x.index_select(0, rows)


def _head(mlp: nn.Sequential, env: torch.Tensor, rows: torch.Tensor | None,
          task: torch.Tensor | None) -> torch.Tensor:
    """``mlp`` over the features ``[env[rows]; task]``. With an index, the first layer is split
    into its env and task columns, so its env part runs once per distinct observation: the same
    sums in another order (equal to float rounding), at a fraction of the cost."""
    if rows is None or not len(mlp):
        feats = _gather(env, rows)
        return mlp(feats if task is None else torch.cat([feats, task], dim=1))
    first = mlp[0]
    assert isinstance(first, nn.Linear)  # _mlp's layers: Linear, activation, Linear, ...
    width = env.shape[1]
    hidden = nn.functional.linear(env, first.weight[:, :width]).index_select(0, rows)
    if task is not None:
        hidden = hidden + nn.functional.linear(task, first.weight[:, width:])
    if first.bias is not None:
        hidden = hidden + first.bias
    return mlp[1:](hidden)


def _input_gates(cell: nn.LSTMCell | nn.GRUCell, x: torch.Tensor,
                 rows: torch.Tensor) -> torch.Tensor:
    """The cell's input-to-gates product for ``x[rows]``, computed once per distinct row."""
    return nn.functional.linear(x, cell.weight_ih, cell.bias_ih).index_select(0, rows)


def _lstm_step(cell: nn.Module, x: torch.Tensor, rows: torch.Tensor | None, h: torch.Tensor,
               c: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``cell(x[rows], (h, c))``. With an index, the input part (half the cell's products,
    the env features are 1,024 wide) runs on the distinct observations only; the rest is
    ``nn.LSTMCell``'s own arithmetic, so it equals the cell to float rounding."""
    assert isinstance(cell, nn.LSTMCell)
    if rows is None:
        return cell(x, (h, c))
    gates = _input_gates(cell, x, rows) + nn.functional.linear(h, cell.weight_hh, cell.bias_hh)
    i, f, g, o = gates.chunk(4, dim=1)
    c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
    return torch.sigmoid(o) * torch.tanh(c), c


def _gru_step(cell: nn.Module, x: torch.Tensor, rows: torch.Tensor | None,
              h: torch.Tensor) -> torch.Tensor:
    """``cell(x[rows], h)``, its input part once per distinct observation (see _lstm_step)."""
    assert isinstance(cell, nn.GRUCell)
    if rows is None:
        return cell(x, h)
    x_r, x_z, x_n = _input_gates(cell, x, rows).chunk(3, dim=1)
    h_r, h_z, h_n = nn.functional.linear(h, cell.weight_hh, cell.bias_hh).chunk(3, dim=1)
    r, z = torch.sigmoid(x_r + h_r), torch.sigmoid(x_z + h_z)
    n = torch.tanh(x_n + r * h_n)
    return (1 - z) * n + z * h


class ActorCritic(nn.Module):
    """Env module + LTL module (+ optional memory) -> actor head and critic head."""

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        action_space: gym.Space,
        propositions: Sequence[str],
        config: ModelConfig | Mapping[str, Any] | None = None,
    ) -> None:
        super().__init__()
        if isinstance(config, Mapping):
            config = ModelConfig.from_dict(config)
        config = config or ModelConfig()
        if not isinstance(observation_space, gym.spaces.Dict):
            raise UserError(f"observation_space must be a gymnasium Dict with 'obs' and/or 'task', "
                             f"got {observation_space!r}")
        self.config = config
        self.observation_space, self.action_space = observation_space, action_space
        self.propositions = tuple(propositions)
        self.vocab = Vocabulary(self.propositions, config.proposition_encoding,
                                config.random_dim, config.random_seed, config.nesting,
                                config.token_set)
        env_space = observation_space.spaces.get("obs")
        if env_space is not None and env_space.shape is not None and not np.prod(env_space.shape):
            env_space = None  # a zero-size observation (bare LTLBootcamp) is no observation
        self.has_env_obs = env_space is not None
        self.env_kind = resolve_env_module(config.env_module, env_space)
        self.env_module = build_env_module(self.env_kind, env_space,
                                           self._proposition_projection(env_space),
                                           mlp_hidden=config.env_mlp_hidden)
        self._env_cache = RowCache(self.env_module, list(self.env_module.parameters()),
                                   ENV_CACHE_ROWS)
        self.ltl_module = self._build_ltl_module(observation_space.spaces.get("task"))
        self._sequence_cache = (RowCache(self.ltl_module, list(self.ltl_module.parameters()),
                                         SEQUENCE_CACHE_ROWS)
                                if isinstance(self.ltl_module, ReachAvoidEncoder) else None)
        self.memory = self._build_memory()
        features = self.memory_width if self.memory is not None else self.env_module.output_dim
        features += self.ltl_module.output_dim if self.ltl_module is not None else 0
        if config.automaton_graph:
            if not isinstance(self.ltl_module, FormulaEncoder) \
                    or "automaton" not in observation_space.spaces:
                raise UserError("automaton_graph encodes obs['automaton'] with the formula "
                                "encoder: it needs a formula encoder and the env option "
                                "automaton={\"observe_state\": true}")
            features += self.ltl_module.output_dim
        if features == 0:
            raise UserError("the model has no input: no env observation and encoder='none'")
        linear = config.heads == "linear" or (config.heads == "auto" and not self.has_env_obs)
        self.heads_kind = "linear" if linear else "mlp"
        self.actor, actor_out = _mlp(features, () if linear else config.actor_hidden, nn.ReLU)
        self.critic, critic_out = _mlp(features, () if linear else config.critic_hidden, nn.Tanh)
        self.value_head = nn.Linear(critic_out, 1)
        self._build_policy_head(action_space, actor_out)
        if config.init == "unit-rows":
            init_unit_rows(self)
        if config.set_init == "embedding" and isinstance(self.ltl_module, ReachAvoidEncoder):
            self.ltl_module.sets.init_as_embedding()

    # --- construction helpers -------------------------------------------------------------
    def _proposition_projection(self, env_space: gym.Space | None) -> torch.Tensor | None:
        """The P x d matrix mapping LetterWorld's letter channels to random encodings, if used."""
        if self.config.proposition_encoding != "random" or self.env_kind != "conv":
            return None
        assert env_space is not None and env_space.shape is not None  # a conv module's image
        channels = env_space.shape[-1]
        if channels != len(self.propositions) + 1:
            raise UserError(
                f"proposition_encoding='random' projects the image's letter channels, so it "
                f"needs the LetterWorld layout: {len(self.propositions)} proposition channels "
                f"+ 1 agent channel, got {channels} channels")
        return self.vocab.proposition_matrix()

    def _build_ltl_module(self, task_space: gym.Space | None,
                          ) -> FormulaEncoder | ProgressVectorEncoder | ReachAvoidEncoder | None:
        cfg = self.config
        if cfg.encoder == "none":
            return None
        if cfg.encoder == "sequence":
            return self._sequence_module()
        if task_space is None:
            raise UserError(f"encoder={cfg.encoder!r} needs a 'task' entry in the observation "
                             "space (task_observation='drop' removes it; use encoder='none')")
        if not self.propositions:
            raise UserError(f"encoder={cfg.encoder!r} needs the env's propositions, got none")
        if cfg.encoder == "myopic":
            want = (len(self.propositions),)
            if not isinstance(task_space, gym.spaces.Box) or task_space.shape != want:
                raise UserError(
                    f"encoder='myopic' needs task_observation='partial' (a Box of shape "
                    f"{want}), got {task_space!r}"
                )
            return ProgressVectorEncoder(len(self.propositions), cfg.myopic_hidden)
        if isinstance(task_space, gym.spaces.Box):
            raise UserError(f"encoder={cfg.encoder!r} needs formula tasks (task_observation "
                             f"'full' or 'none'), got a vector task space {task_space!r}; "
                             "use encoder='myopic'")
        if cfg.encoder == "gnn":
            return build_encoder("gnn", self.vocab, hidden=cfg.gnn_hidden, steps=cfg.gnn_steps,
                                 input_mode=cfg.gnn_input, bias=cfg.gnn_bias, output=cfg.gnn_output,
                                 cache_size=cfg.cache_size)
        return build_encoder(cfg.encoder, self.vocab, hidden=cfg.rnn_hidden,
                             layers=cfg.rnn_layers, variant=cfg.rnn_variant,
                             embedding=cfg.rnn_embedding, cache_size=cfg.cache_size)

    def _sequence_module(self) -> ReachAvoidEncoder:
        """The reach-avoid sequence encoder, sized by ``obs["sequence"]``'s space."""
        space = self.observation_space.spaces.get("sequence")
        slots = len(self.propositions) + 1
        if not isinstance(space, gym.spaces.Box) or space.shape is None \
                or len(space.shape) != 2 or space.shape[1] != 2 * slots + 3:
            raise UserError(f"encoder='sequence' needs obs['sequence'] of shape (L, "
                            f"{2 * slots + 3}) (ltlrl.envs.sequence), got {space!r}")
        return ReachAvoidEncoder(slots, self.config.set_hidden, self.config.sequence_hidden)

    def _build_memory(self) -> nn.Module | None:
        cfg = self.config
        if not cfg.recurrent:
            return None
        if self.env_module.output_dim == 0:
            raise UserError("recurrent=True puts a memory after the env module, but this "
                             "observation space has no env observation ('obs')")
        cell = nn.LSTMCell if cfg.memory == "lstm" else nn.GRUCell
        return cell(self.env_module.output_dim, self.memory_width)

    def _build_policy_head(self, action_space: gym.Space, width: int) -> None:
        if isinstance(action_space, gym.spaces.Discrete):
            self.continuous = False
            self.logits = nn.Linear(width, int(action_space.n))
        elif isinstance(action_space, gym.spaces.Box) and len(action_space.shape) == 1:
            self.continuous = True
            dim = int(action_space.shape[0])
            self.mean_head = nn.Linear(width, dim)
            if self.config.gaussian_head in ("logstd", "squashed"):
                self.log_std = nn.Parameter(torch.full((dim,), LOGSTD_INIT))
            else:
                self.std_head = nn.Linear(width, dim)
        else:
            raise UserError(f"action space must be Discrete or a 1-d Box, got {action_space!r}")

    # --- state ----------------------------------------------------------------------------
    @property
    def recurrent(self) -> bool:
        return self.memory is not None

    @property
    def memory_width(self) -> int:
        """Width of the memory cell's output h; 0 when not recurrent."""
        if not self.config.recurrent:
            return 0
        return self.config.memory_size or self.env_module.output_dim

    @property
    def state_size(self) -> int:
        """Width of the recurrent state ([h, c] for an LSTM memory); 0 when not recurrent."""
        return self.memory_width * (2 if self.config.memory == "lstm" else 1)

    @property
    def device(self) -> torch.device:
        return self.value_head.weight.device

    def initial_state(self, batch: int) -> torch.Tensor | None:
        """Zero recurrent state for ``batch`` environments (None when not recurrent)."""
        if self.memory is None:
            return None
        return torch.zeros(batch, self.state_size, device=self.device)

    # --- forward --------------------------------------------------------------------------
    def forward(
        self,
        obs: Mapping[str, Any],
        state: torch.Tensor | None = None,
        done_mask: Any = None,
    ) -> tuple[Distribution, torch.Tensor, torch.Tensor | None]:
        """Action distribution, value (N,) and new recurrent state for a batch of observations."""
        env_x, batch = self._env_input(obs)
        env, rows = self._distinct_env_features(env_x)
        new_state = None
        if self.memory is not None:
            env, new_state = self._step_memory(env, rows, state, done_mask, batch)
            rows = None
        task = self._task_embedding(obs, batch)
        value = self.value_head(_head(self.critic, env, rows, task)).squeeze(1)
        return self._distribution(_head(self.actor, env, rows, task)), value, new_state

    def _env_features(self, x: torch.Tensor) -> torch.Tensor:
        """The env module's output for a batch, one row per observation."""
        return _gather(*self._distinct_env_features(x))

    def _distinct_env_features(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        """``(features, rows)``: the env module's output with ``features[rows]`` one row per
        observation (``rows`` None: one already). Repeated observations (LetterWorld's fixed map
        has one per agent position) go through the module, and the heads' first layers, once,
        so their gradients are summed before those backward passes instead of inside them.
        Without gradients (rollouts, evaluation) they are also remembered across calls
        (:meth:`_remembered`), unless the first ``ENV_CACHE_PROBE`` lookups found no
        repeat (ZoneEnv's continuous observations): then the lookups would only cost time."""
        if not self.env_module.output_dim:
            return self.env_module(x), None
        if not torch.is_grad_enabled() and x.device.type == "cpu":
            if self._env_cache.hits == 0 and self._env_cache.lookups >= ENV_CACHE_PROBE:
                return self.env_module(x), None   # continuous observations never repeat
            return self._remembered(x)
        return self._grouped(x)

    def _grouped(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        """The env module's output for each distinct row of ``x``, and the rows' index into it."""
        groups = unique_rows(x) if x.shape[0] > 1 else None
        if groups is None:
            return self.env_module(x), None
        first, inverse = groups
        return self.env_module(x.index_select(0, first)), inverse

    def _remembered(self, x: torch.Tensor) -> tuple[torch.Tensor, None]:
        """The env module's output for ``x``, each distinct observation computed once for as
        long as the module's weights stay the same (``RowCache``)."""
        return self._env_cache(x), None

    def _env_input(self, obs: Mapping[str, Any]) -> tuple[torch.Tensor, int]:
        if not isinstance(obs, Mapping):
            raise TypeError(
                f"observations must be a dict with 'obs'/'task', got {type(obs).__name__}"
            )
        if self.has_env_obs:
            if "obs" not in obs:
                raise ValueError(f"observation lacks 'obs' (has {sorted(obs)})")
            x = torch.as_tensor(np.asarray(obs["obs"]) if not torch.is_tensor(obs["obs"])
                                else obs["obs"], dtype=torch.float32, device=self.device)
            return x, int(x.shape[0])
        if "task" not in obs:
            raise ValueError(f"observation lacks 'task' (has {sorted(obs)})")
        batch = len(obs["task"])
        return torch.zeros(batch, 0, device=self.device), batch

    def _step_memory(self, feats: torch.Tensor, rows: torch.Tensor | None,
                     state: torch.Tensor | None, done_mask: Any,
                     batch: int) -> tuple[torch.Tensor, torch.Tensor]:
        """One memory step over ``feats[rows]``: (h, the new state)."""
        if state is None:
            state = self.initial_state(batch)
        state = torch.as_tensor(state, dtype=torch.float32, device=self.device)
        if state.shape != (batch, self.state_size):
            raise ValueError(f"recurrent state must have shape ({batch}, {self.state_size}), "
                             f"got {tuple(state.shape)}")
        if done_mask is not None:
            done = torch.as_tensor(np.asarray(done_mask) if not torch.is_tensor(done_mask)
                                   else done_mask, device=self.device)
            state = state * (1.0 - done.reshape(batch, 1).float())
        assert self.memory is not None  # only recurrent models step a memory
        m = self.memory_width
        if self.config.memory == "lstm":
            h, c = _lstm_step(self.memory, feats, rows, state[:, :m], state[:, m:])
            return h, torch.cat([h, c], dim=1)
        h = _gru_step(self.memory, feats, rows, state)
        return h, h

    def _task_embedding(self, obs: Mapping[str, Any], batch: int) -> torch.Tensor | None:
        module = self.ltl_module
        if module is None:
            return None
        key = "sequence" if isinstance(module, ReachAvoidEncoder) else "task"
        if key not in obs:
            raise ValueError(f"observation lacks {key!r} (has {sorted(obs)})")
        task = obs[key]
        if isinstance(module, (ProgressVectorEncoder, ReachAvoidEncoder)):
            vec = task if torch.is_tensor(task) else torch.as_tensor(np.asarray(task, np.float32))
            if self._sequence_cache is not None and not torch.is_grad_enabled() \
                    and vec.device.type == "cpu":
                return self._sequence_cache(vec).to(self.device)   # rollouts, evaluation
            groups = unique_rows(vec) if isinstance(module, ReachAvoidEncoder) else None
            if groups is None:
                return module(vec.to(self.device))
            # an episode keeps its sequence for many steps: each distinct one is encoded once
            first, inverse = groups
            return module(vec.index_select(0, first).to(self.device)).index_select(
                0, inverse.to(self.device))
        assert isinstance(module, FormulaEncoder)
        embedded = self._embed(module, task, batch)
        if self.config.automaton_graph:
            embedded = torch.cat([embedded, self._embed(module, obs["automaton"], batch)], dim=1)
        return embedded

    @staticmethod
    def _embed(module: FormulaEncoder, formulas: Any, batch: int) -> torch.Tensor:
        """The encoder's embedding of one formula per observation."""
        formulas = list(formulas)
        if len(formulas) != batch:
            raise ValueError(f"{len(formulas)} tasks for {batch} env observations")
        frozen = not any(p.requires_grad for p in module.parameters())
        if frozen or not torch.is_grad_enabled():
            return module.embed_formulas(formulas)
        return module(formulas)

    def _distribution(self, hidden: torch.Tensor) -> Distribution:
        if not self.continuous:
            return Categorical(logits=self.logits(hidden), validate_args=False)
        head = self.config.gaussian_head
        mean = self.mean_head(hidden)
        if head == "squashed":
            std = self.log_std.exp().expand_as(mean)
            return _SquashedGaussian(Normal(mean, std, validate_args=False), 1,
                                     validate_args=False)
        if head == "logstd":
            mean = 2 * torch.tanh(mean)
            std = self.log_std.exp().expand_as(mean)
        else:
            spread = self.std_head(hidden)
            if head == "authors":
                mean, spread = 2 * torch.tanh(mean), torch.tanh(spread)
            std = nn.functional.softplus(spread) + 1e-3
        joint = _DimensionMeanEntropy if head != "independent" else Independent
        return joint(Normal(mean, std, validate_args=False), 1, validate_args=False)

    # --- trainer API ------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: Mapping[str, Any], state: torch.Tensor | None = None,
            done_mask: Any = None, deterministic: bool = False) -> ActResult:
        """Sample (or take the mode of) actions for a batch; numpy out, no gradients."""
        dist, value, new_state = self(obs, state, done_mask)
        if deterministic:
            actions = dist.mean if self.continuous else dist.probs.argmax(dim=-1)
        else:
            actions = dist.sample()
        log_probs = dist.log_prob(actions)
        return ActResult(actions.cpu().numpy(), log_probs.cpu().numpy(), value.cpu().numpy(),
                         new_state)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = False) -> tuple[Any, np.ndarray | None]:
        """``(action, state)`` for one observation or a batch exactly as gymnasium returns
        them (Stable-Baselines3's ``predict``; see ``ltlrl.agents.predict``)."""
        from .predict import predict
        return predict(self, self.observation_space, observation, state, episode_start,
                       deterministic)

    def clip_actions(self, actions: np.ndarray) -> np.ndarray:
        """Gaussian samples clipped into the Box action space, or squashed into it by tanh for
        the ``squashed`` head (identity for Discrete)."""
        if not self.continuous:
            return actions
        assert isinstance(self.action_space, gym.spaces.Box)  # continuous: a Box
        low, high = self.action_space.low, self.action_space.high
        if self.config.gaussian_head == "squashed":
            squashed = low + (np.tanh(actions) + 1.0) * 0.5 * (high - low)
            return np.clip(squashed, low, high).astype(self.action_space.dtype, copy=False)
        return np.clip(actions, low, high)

    def evaluate_actions(self, obs: Mapping[str, Any], actions: Any,
                         state: torch.Tensor | None = None, done_mask: Any = None) -> EvalResult:
        """Log-probs, entropies and values (with gradients) of given actions, for PPO."""
        dist, value, new_state = self(obs, state, done_mask)
        acts = actions if torch.is_tensor(actions) else torch.as_tensor(np.asarray(actions))
        acts = acts.to(self.device)
        acts = acts.float() if self.continuous else acts.long()
        return EvalResult(dist.log_prob(acts), dist.entropy(), value, new_state)

    def start_update(self, obs: Mapping[str, Any]) -> None:
        """Called with a rollout's observations before PPO's epochs over it: with
        ``rnn_padding="rollout"`` a padded-last GRU/LSTM pads every minibatch to the rollout's
        longest formula, as the authors' code did, until :meth:`clear_cache`."""
        module = self.ltl_module
        if isinstance(module, SequenceEncoder) and module.embedding is not None \
                and self.config.rnn_padding == "rollout" and "task" in obs:
            module.pad_floor = max(len(module.token_ids(f)) for f in set(obs["task"]))

    def clear_cache(self) -> None:
        """Drop cached formula embeddings and env features, and end the update's padding (the
        trainer calls this after each update)."""
        self._env_cache.clear()
        if self._sequence_cache is not None:
            self._sequence_cache.clear()
        if isinstance(self.ltl_module, SequenceEncoder):
            self.ltl_module.pad_floor = 0
        if isinstance(self.ltl_module, FormulaEncoder):
            self.ltl_module.clear_cache()

    def parameter_counts(self) -> dict[str, int]:
        """Trainable parameters per module and in total."""
        heads = [self.actor, self.critic, self.value_head]
        heads += [self.logits] if not self.continuous else [self.mean_head, self.std_head]
        counts = {
            "env": count_parameters(self.env_module),
            "ltl": count_parameters(self.ltl_module),
            "memory": count_parameters(self.memory),
            "rl": sum(count_parameters(m) for m in heads),
        }
        counts["total"] = count_parameters(self)
        return counts


def build_model(
    observation_space: gym.spaces.Dict,
    action_space: gym.Space,
    propositions: Sequence[str],
    config: ModelConfig | Mapping[str, Any] | None = None,
) -> ActorCritic:
    """The actor-critic for an env's spaces and propositions (see ``ModelConfig``)."""
    return ActorCritic(observation_space, action_space, propositions, config)
