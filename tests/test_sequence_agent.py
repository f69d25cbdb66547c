"""The ``seq`` agent: set encoder, curriculum, sequence env rewards, planner, training, resume."""

import csv
import pickle

import gymnasium as gym
import numpy as np
import pytest
import torch
from letter_pad import PROPS, LetterPad, letters

from ltlcore import parse
from ltlcore.automata.reach_avoid import (
    ReachAvoid,
    Step,
    TooManySequences,
    greedy_reach_avoid,
    reach_avoid,
)
from ltlrl.agents.planner import (
    ENUMERATION_CAP,
    PlanningPolicy,
    SequencePlanner,
    candidate_sequences,
)
from ltlrl.agents.sequence_encoder import ReachAvoidEncoder, SetEncoder
from ltlrl.envs.automaton import AutomatonRun, task_automaton
from ltlrl.envs.curriculum import Curriculum, Stage, make_curriculum
from ltlrl.envs.sequence import SequenceEnv, SequenceLayout, make_sequence_vec
from ltlrl.errors import UserError
from ltlrl.evaluation import evaluate_formulas
from ltlrl.training import make_config, train
from ltlrl.training.checkpoint import load_checkpoint, load_run
from ltlrl.training.logging import read_log


def reach(*names, avoid=(), epsilon=False):
    return Step(0, 1, letters(*names), letters(*avoid), epsilon)


# --------------------------------------------------------------------------- the encoder

def test_set_encoder_is_permutation_invariant_and_tells_sets_apart():
    torch.manual_seed(0)
    enc = SetEncoder(6, 16)
    x = torch.randn(3, 5, 6)
    mask = torch.tensor([[1, 1, 0, 1, 0], [1, 0, 0, 0, 0], [1, 1, 1, 1, 1]], dtype=torch.float32)
    perm = torch.randperm(5)
    out = enc(x, mask)
    torch.testing.assert_close(enc(x[:, perm], mask[:, perm]), out)
    assert not torch.allclose(out[0], out[1])  # other members, another embedding
    # the slot form (one-hot letters) is the same network on the identity's rows
    slots = torch.tensor([[1.0, 0, 1, 0, 0, 1]])
    eye = torch.eye(6).unsqueeze(0)
    torch.testing.assert_close(enc.of_slots(slots), enc(eye, slots))


def test_sequence_encoder_reads_order_and_ignores_padding():
    torch.manual_seed(0)
    layout = SequenceLayout(PROPS, 4)
    enc = ReachAvoidEncoder(layout.slots, 8, 16)
    ab = layout.encode([reach("a"), reach("b")], None, PROPS)
    ba = layout.encode([reach("b"), reach("a")], None, PROPS)
    out = enc(torch.as_tensor(np.stack([ab, ba])))
    assert out.shape == (2, 16)
    assert not torch.allclose(out[0], out[1])
    padded = ab.copy()
    padded[2:, : 2 * layout.slots] = 1.0  # junk in invalid rows (their valid flag is 0)
    torch.testing.assert_close(enc(torch.as_tensor(padded[None])), out[:1])


def test_layout_maps_the_empty_letter_to_every_letter_outside_the_task():
    layout = SequenceLayout(PROPS)
    mask = layout.letter_mask(letters(""), atoms=("a", "b"))
    assert mask.tolist() == [1, 0, 0, 1, 1, 1]  # ∅, c, d, e
    with pytest.raises(UserError, match="one-hot"):
        layout.letter_mask(frozenset({frozenset({"a", "b"})}), PROPS)


# --------------------------------------------------------------------------- the curriculum

def test_curriculum_advances_exactly_when_the_window_passes_the_threshold():
    cur = Curriculum(PROPS, stages=(Stage("one"), Stage("two"), Stage("three")), threshold=0.8,
                     window=10)
    outcomes = [False] * 3 + [True] * 6  # 9 episodes: the window is not full yet
    assert not any(cur.record(x) for x in outcomes)
    assert not cur.record(True)          # 7 of 10: below
    assert cur.stage == 0
    assert cur.record(True)              # the oldest failure drops out: 8 of 10 passes
    assert cur.stage == 1 and not cur.recent
    for _ in range(10):
        cur.record(True)
    assert cur.stage == 2
    assert not any(cur.record(True) for _ in range(30))  # the last stage stays
    assert cur.log_fields() == {"curriculum_stage": 3}


def test_curriculum_stages_draw_what_they_say():
    rng = np.random.default_rng(0)
    first = Curriculum(PROPS)
    for _ in range(20):
        s = first.sample(rng)
        assert len(s.prefix) == 1 and not s.loop and not s.prefix[0].avoid
    last = Curriculum(PROPS, stage=3)
    drawn = [last.sample(rng) for _ in range(200)]
    assert any(s.loop for s in drawn) and any(not s.loop for s in drawn)
    assert any(x.epsilon for s in drawn for x in s.steps)
    for s in drawn:
        for x in s.steps:
            assert not (x.reach & x.avoid)


def one_step(reach, avoid):
    return ReachAvoid((Step(0, 1, letters(reach), letters(avoid)),), ())


def test_adaptive_curriculum_draws_the_failed_pairs_and_passes_on_their_mean():
    assert make_curriculum(PROPS, "adaptive").threshold == 0.95
    assert make_curriculum(PROPS).threshold == 0.9 and make_curriculum(PROPS).stages[0].name \
        == "reach-1"
    cur = make_curriculum(PROPS, "adaptive", threshold=0.955)
    assert cur.current.name == "reach-avoid-pairs"
    pairs = [(p, q) for p in PROPS for q in PROPS if p != q]
    for p, q in pairs:                       # every pair succeeds 5 times but (a, b)
        for _ in range(5):
            assert not cur.record((p, q) != ("a", "b"), one_step(p, q))
    assert cur.stage == 0                    # the mean over the 20 pairs is 0.95
    rng = np.random.default_rng(0)
    drawn = [cur.sample(rng) for _ in range(200)]
    assert all(len(s.steps) == 1 and not s.loop for s in drawn)
    # (a, b) weighs 1 against 19 pairs at exp(-1 / 0.1): it is nearly every draw
    assert sum(s.steps[0].reach == letters("a") and s.steps[0].avoid == letters("b")
               for s in drawn) >= 190
    assert not cur.record(True, ReachAvoid((), ()))   # not a pair's episode: not counted
    assert cur.record(True, one_step("a", "b"))   # (a, b) at 1 of its last 5: mean 0.96
    assert cur.current.name == "reach-avoid-1"
    with pytest.raises(UserError, match="unknown sequence curriculum 'gentle'"):
        make_curriculum(PROPS, "gentle")


def test_adaptive_stages_never_avoid_the_letter_just_reached():
    rng = np.random.default_rng(1)
    for stage in (1, 2, 3):
        cur = make_curriculum(PROPS, "adaptive")
        cur.stage = stage
        for _ in range(300):
            s = cur.sample(rng)
            for before, step in zip(s.steps, s.steps[1:]):
                assert not (step.avoid & before.reach), (stage, s)
            assert all(not (x.reach & x.avoid) for x in s.steps)
    staged = make_curriculum(PROPS)
    staged.stage = 2
    drawn = [staged.sample(rng) for _ in range(300)]   # the staged curriculum may, as it did
    assert any(step.avoid & before.reach for s in drawn
               for before, step in zip(s.steps, s.steps[1:]))


def test_a_curriculum_pickled_under_its_old_module_name_still_loads():
    """Checkpoints from before ltlrl.envs.curriculum name ltlrl.envs.sequence's classes."""
    cur = make_curriculum(PROPS, "adaptive")
    cur.stage = 2
    new = pickle.dumps(cur, protocol=0)
    assert b"ltlrl.envs.curriculum" in new
    old = new.replace(b"ltlrl.envs.curriculum", b"ltlrl.envs.sequence")
    loaded = pickle.loads(old)
    assert isinstance(loaded, Curriculum) and loaded == cur and loaded.current.name == \
        "reach-avoid-2"


def test_a_random_walk_passes_the_staged_first_stage_but_not_the_adaptive_one():
    """The reason for the adaptive curriculum: on LetterWorld a random walk reaches one given
    letter within the time limit about 90% of the time, but meets the avoided one first
    about half the time."""
    rates = {}
    for name in ("staged", "adaptive"):
        vec = make_sequence_vec("letterworld", 1, seed=0, curriculum=name)
        env, wins = vec.envs[0], []
        env.action_space.seed(0)
        for episode in range(300):
            env.reset(seed=episode)
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(env.action_space.sample())
                done = terminated or truncated
            wins.append(info["satisfied"])
            vec.curriculum.stage = 0
        rates[name] = float(np.mean(wins))
        vec.close()
    assert rates["staged"] > 0.85 and rates["adaptive"] < 0.6, rates


# --------------------------------------------------------------------------- the env

def play(seq, actions, max_steps=20):
    env = SequenceEnv(LetterPad(), Curriculum(PROPS), max_steps, SequenceLayout(PROPS, 4))
    obs, _ = env.reset(seed=0, options={"sequence": seq})
    out = [obs]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info))
    return env, out


def test_sequence_env_rewards_completion_and_punishes_avoid_sets():
    seq = ReachAvoid((reach("a", avoid=("c",)), reach("b")), ())
    env, out = play(seq, [1, 0, 2, 1])  # b (wait), a (step 1 done), c (allowed now), b: done
    assert [o[1] for o in out[1:]] == [0.0, 0.0, 0.0, 1.0]
    assert [o[2] for o in out[1:]] == [False, False, False, True]
    assert out[-1][4]["satisfied"] and not out[-1][4]["falsified"]
    layout = env.layout
    assert out[0]["sequence"][0, 1] == 1 and out[0]["sequence"][0, layout.slots + 3] == 1
    assert out[2][0]["sequence"][0, 2] == 1 and out[2][0]["sequence"][1, -1] == 0  # b left
    _, out = play(seq, [1, 2])  # c while a is still to reach: lost
    assert out[-1][1] == -1.0 and out[-1][2] and out[-1][4]["falsified"]


def test_sequence_env_loops_pay_each_lap_and_passes_epsilon_steps():
    seq = ReachAvoid((reach("a"),), (reach("b"), reach("c")))
    env, out = play(seq, [0, 1, 2, 1, 2, 1], max_steps=6)
    assert [o[1] for o in out[1:]] == [0.0, 0.0, 1.0, 0.0, 1.0, 0.0]
    assert not any(o[2] for o in out[1:]) and out[-1][3]  # runs to the time limit
    assert out[-1][4]["laps"] == 2
    first = out[3][0]["sequence"]  # back at the loop's start: both loop steps, loop-flagged
    assert first[0, 2] == 1 and first[1, 3] == 1 and first[:2, -2].tolist() == [1, 1]
    stay = ReachAvoid((reach(epsilon=True),),
                      (Step(1, 1, letters("", "b", "c", "d", "e"), letters("a")),))
    _, out = play(stay, [5, 1, 0])
    assert out[0]["sequence"][0, -3] == 0  # the ε-step is passed at once
    assert [o[1] for o in out[1:]] == [1.0, 1.0, -1.0]


# --------------------------------------------------------------------------- the planner

def _obs(task, state, formula=None):
    return {"task": (formula or task,), "automaton_task": (task,),
            "automaton_state": np.array([state]), "obs": np.zeros((1, 2), np.float32)}


def test_planner_picks_the_highest_valued_sequence_and_replans_on_change():
    layout = SequenceLayout(PROPS, 6)
    planner = SequencePlanner(layout, epsilon_base=6, epsilon_actions=2)
    task = parse("F(a & F c) | F(b & F d)")
    prefer = {"b": 1}

    def critic(row, seqs):  # the value: whether the first step reaches the preferred letter
        return seqs[:, 0, 1 + PROPS.index(next(iter(prefer)))]

    (plan,) = planner.plan(_obs(task, -1), np.array([True]), critic)
    assert plan.sequence.steps[0].reach == letters("b")
    prefer.clear(); prefer["a"] = 1
    (same,) = planner.plan(_obs(task, -1), np.array([False]), critic)
    assert same is plan and planner.replans == 1  # no state change: no re-plan
    moved = parse("F d")                                 # progressed after b
    (new,) = planner.plan(_obs(task, -1, moved), np.array([False]), critic)
    assert planner.replans == 2 and new.sequence.steps[0].reach == letters("d")


def test_planner_takes_the_epsilon_jump_its_sequence_says():
    layout = SequenceLayout(PROPS, 6)
    planner = SequencePlanner(layout, epsilon_base=6, epsilon_actions=2)
    task = parse("F G !a")
    ldba = task_automaton(task, "one-hot")

    def critic(row, seqs):  # prefer jumping at once
        return seqs[:, 0, 2 * layout.slots]

    (plan,) = planner.plan(_obs(task, ldba.initial), np.array([True]), critic)
    assert not plan.sequence.steps[0].epsilon and plan.epsilon_action is None
    assert plan.sequence.steps[1].epsilon  # reach a letter that is not a, then jump
    after = plan.sequence.steps[0].target
    (plan,) = planner.plan(_obs(task, after), np.array([False]), critic)
    assert plan.sequence.steps[0].epsilon
    run = AutomatonRun(ldba)
    run.state = after
    assert plan.epsilon_action == 6 + run.jump_targets().index(plan.sequence.steps[0].target)


def acting_policy(world: str, task: str, jump_first: bool = True):
    """A seq run's untrained policy in the automaton env it acts in (``acting_env_options``)
    on ``task``, with a stub critic that values sequences starting with an ε-jump most."""
    from ltlrl.training.factories import acting_env_options, sequence_model
    cfg = make_config(world, "avoidance", "seq", num_envs=1, out="unused")
    options = acting_env_options(cfg, {"tasks": task})
    env = gym.make({"letterworld": "ltlrl/LetterWorld-v0", "zones": "ltlrl/ZoneEnv-v0"}[world],
                   **options)
    vec = gym.vector.SyncVectorEnv([lambda: env])
    vec.propositions = env.unwrapped.propositions
    policy = sequence_model(cfg, vec)
    slots = policy.planner.layout.slots
    if jump_first:
        policy.values = lambda row, seqs: seqs[:, 0, 2 * slots]
    return policy, vec, options


def test_planning_policy_jumps_in_the_automaton_env():
    policy, vec, _ = acting_policy("letterworld", "F G !a")
    obs, info = vec.reset(seed=0)
    start, jumped = np.array([True]), None
    for _ in range(10):  # reach a letter that is not a (any first move but onto a), then jump
        state = int(obs["automaton_state"][0])
        res = policy.act(obs, None, start)
        obs, _, _, _, info = vec.step(res.actions)
        start = np.array([False])
        if res.actions[0] >= 4:  # Discrete(4) world moves, then the ε-jumps
            jumped = (res.actions[0], state, int(obs["automaton_state"][0]), info["epsilon"][0])
            break
    assert jumped is not None and jumped[0] == 4 and jumped[3] and jumped[1] != jumped[2]
    assert policy.planner.replans >= 2
    vec.close()


def test_planning_policy_jumps_on_a_box_world_through_its_extra_component():
    policy, vec, options = acting_policy("zones", "F G !blue")
    assert options["automaton"]["epsilon_actions"] == 1
    obs, info = vec.reset(seed=0)
    start, jumped = np.array([True]), None
    for _ in range(10):  # a step outside the zones, then the jump into the G !blue part
        before = int(obs["automaton_state"][0])
        res = policy.act(obs, None, start)
        assert res.actions.shape == (1, 3)
        clipped = policy.clip_actions(res.actions * 10)
        assert np.all(np.abs(clipped[0, :2]) <= 1) and clipped[0, 2] == res.actions[0, 2] * 10
        obs, _, _, _, info = vec.step(clipped)
        start = np.array([False])
        if res.actions[0, 2] > 0:
            jumped = (before, int(obs["automaton_state"][0]), info["epsilon"][0])
            break
    assert jumped is not None and jumped[2] and jumped[0] != jumped[1]
    assert policy.act(obs, None, start).actions[0, 2] < 0   # in the G !blue part: world moves
    vec.close()


def counted_sequence_encoder(monkeypatch, count: int, seed: int):
    """An untrained seq model's net, ``count`` distinct random sequences for it, the batch
    sizes its encoder's forward is called with, the real forward, and the vector env."""
    policy, vec, _ = acting_policy("letterworld", "F a", jump_first=False)
    net = policy.net
    encoder = net.ltl_module
    rng = np.random.default_rng(seed)
    distinct = (rng.random((count, 8, 2 * encoder.slots + 3)) < 0.3).astype(np.float32)
    distinct[..., -1] = 1.0                   # every step valid
    seen: list[int] = []
    real = type(encoder).forward
    monkeypatch.setattr(type(encoder), "forward",
                        lambda self, seq: seen.append(len(seq)) or real(self, seq))
    return net, distinct, seen, real, vec


def test_repeated_sequences_are_encoded_once_with_the_same_embeddings(monkeypatch):
    net, distinct, seen, real, vec = counted_sequence_encoder(monkeypatch, 3, seed=0)
    encoder = net.ltl_module
    rows = distinct[np.random.default_rng(0).integers(0, 3, 40)]
    grouped = net._task_embedding({"sequence": rows}, 40)
    assert seen == [3]
    expected = real(encoder, torch.as_tensor(rows))
    torch.testing.assert_close(grouped, expected)
    vec.close()


def test_rollouts_remember_each_sequence_until_the_weights_change(monkeypatch):
    net, distinct, seen, real, vec = counted_sequence_encoder(monkeypatch, 4, seed=1)
    encoder = net.ltl_module
    with torch.no_grad():
        first = net._task_embedding({"sequence": distinct[[0, 1, 0]]}, 3)
        second = net._task_embedding({"sequence": distinct[[1, 2, 0, 3]]}, 4)
        assert seen == [2, 2]                 # rows 0, 1; then only the new rows 2, 3
        expected = real(encoder, torch.as_tensor(distinct))
    torch.testing.assert_close(first, expected[[0, 1, 0]], rtol=0, atol=1e-6)
    torch.testing.assert_close(second, expected[[1, 2, 0, 3]], rtol=0, atol=1e-6)
    with torch.no_grad():
        for p in encoder.parameters():
            p.add_(0.1)                       # new weights: nothing stale is returned
        after = net._task_embedding({"sequence": distinct[[0]]}, 1)
        assert seen[-1] == 1
        torch.testing.assert_close(after, real(encoder, torch.as_tensor(distinct[[0]])),
                                   rtol=0, atol=1e-6)
    net.clear_cache()
    assert len(net._sequence_cache) == 0
    vec.close()


# --------------------------------------------------------------------------- training

def seq_config(out, frames=512):
    return make_config("letterworld", "avoidance", "seq", frames=frames, num_envs=4,
                       out=str(out), checkpoint_every=1, progress_bar=False, tensorboard=False,
                       ppo_overrides={"steps_per_update": 128, "epochs": 2, "minibatch_size": 64},
                       env_kwargs={"window": 8})


def test_seq_preset_is_deepltls_letterworld_settings():
    cfg = make_config("letterworld", "avoidance", "seq")
    assert (cfg.ppo.epochs, cfg.ppo.minibatch_size, cfg.ppo.discount) == (8, 256, 0.94)
    assert cfg.env_kwargs["map_mode"] == "fresh" and "DeepLTL" in cfg.preset
    with pytest.raises(UserError, match="env observation"):
        make_config("bootcamp", "avoidance", "seq")


def test_tiny_seq_run_logs_its_stage_evaluates_on_formulas_and_resumes(tmp_path):
    cfg = seq_config(tmp_path / "run")
    train(cfg, max_updates=2)
    saved = pickle.loads(load_checkpoint(tmp_path / "run" / "checkpoint.pt")["envs"])
    run = train(cfg, resume=True)
    assert run.updates == 4 and (tmp_path / "run" / "model.pt").is_file()
    with open(tmp_path / "run" / "log.csv", newline="") as handle:
        header = next(csv.reader(handle))
    assert header[-1] == "curriculum_stage"
    log = read_log(tmp_path / "run")
    assert [r["update"] for r in log] == [1, 2, 3, 4]
    assert log[1]["curriculum_stage"] == saved.curriculum.stage + 1  # restored on resume
    assert all(a["curriculum_stage"] <= b["curriculum_stage"] for a, b in zip(log, log[1:]))
    suite = tmp_path / "suite.ltl"
    suite.write_text("F(a & F b)\nG F a & G F b\n")
    loaded = load_run(tmp_path / "run")
    assert isinstance(loaded.model, PlanningPolicy)
    (_, finite), (_, infinite) = evaluate_formulas(loaded, suite, episodes=2, maps="fresh")
    assert len(finite.lengths) == 2 and not finite.visits
    assert len(infinite.visits) == 2
    assert loaded.model.planner.replans >= 4


def test_greedy_sequence_follows_the_nearest_acceptance_when_enumeration_is_too_big():
    seq = greedy_reach_avoid(task_automaton(parse("!c U (a & F b)"), "one-hot"))
    assert [x.reach for x in seq.prefix] == [letters("a"), letters("b")]
    assert seq.prefix[0].avoid == letters("c") and seq.loop[0].accepting
    rec = greedy_reach_avoid(task_automaton(parse("G F a & G F b"), "one-hot"))
    assert any(x.accepting for x in rec.loop)
    reached = {p for x in rec.steps for letter in x.reach for p in letter}
    assert {"a", "b"} <= reached
    big = parse("!f U (d & !k U (b & !g U h)) & !c U (e & !l U (a & !j U i))")
    ldba = task_automaton(big, "one-hot")
    with pytest.raises(TooManySequences):
        reach_avoid(ldba, max_sequences=ENUMERATION_CAP)
    (only,) = candidate_sequences(ldba, ldba.initial, 16)
    assert only == greedy_reach_avoid(ldba) and any(x.epsilon for x in only.steps)
    assert [x.reach for x in only.prefix[:2]] == [letters("d"), letters("b")]
    planner = SequencePlanner(SequenceLayout(tuple("abcdefghijkl")), 4, 4)
    (plan,) = planner.plan(_obs(big, -1), np.array([True]), lambda row, seqs: seqs[:, 0, 0])
    assert plan.epsilon_action is None  # a co-safe task: its jumps are the planner's own
    assert not any(x.epsilon for x in plan.sequence.steps)
    assert plan.sequence.steps[0].reach == letters("d")


def test_acting_env_options_show_the_planner_the_automaton_run():
    from ltlrl.training.factories import acting_env_options
    cfg = seq_config("unused")
    out = acting_env_options(cfg, {**cfg.env_kwargs, "tasks": "avoidance"})
    assert out["automaton"]["observe_run"] and "window" not in out
    assert out["map_mode"] == "fresh" and out["task_observation"] == "full"
    gnn = make_config("letterworld", "avoidance", "gnn", out="unused")
    assert acting_env_options(gnn, {"map_mode": "fixed"}) == {"map_mode": "fixed"}


def test_set_init_embedding_draws_letters_as_an_embedding_and_spreads_the_tasks_apart():
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    from sequence_init import stage_one_spread as _stage_one_spread

    for seed in (1, 2):
        plain, plain_w = _stage_one_spread({}, seed)
        embed, embed_w = _stage_one_spread({"set_init": "embedding"}, seed)
        assert torch.allclose(plain_w.norm(dim=1), torch.ones(plain_w.shape[0]), atol=1e-5)
        assert 0.8 < float(embed_w.std()) < 1.2           # N(0, 1) entries, not unit rows
        assert embed > 2 * plain, (seed, plain, embed)    # measured: about 3.5x
    from ltlrl.agents.model import ModelConfig
    with pytest.raises(UserError, match="set_init"):
        ModelConfig(set_init="normal")  # type: ignore[arg-type]
