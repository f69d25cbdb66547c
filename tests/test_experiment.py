"""Experiment files: parsing, checking, scales and expansion into trials."""

from pathlib import Path

import pytest

from ltlrl.experiments.files import expand, load_experiment

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"


def write(tmp_path: Path, text: str, name: str = "exp.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


BASE = """
env = "letterworld"
tasks = ["avoidance", "partially-ordered"]
methods = ["gnn", "gnn-pre", "myopic"]
seeds = 2
frames = 10_000
[pretraining]
frames = 5_000
[evaluation]
splits = ["iid", "depth"]
episodes = 7
[scales.small]
seeds = [5]
frames = 2_048
pretraining = { frames = 1_024 }
"""


def test_expansion_is_families_by_methods_by_seeds_with_pretraining_first(tmp_path):
    trials = expand(load_experiment(write(tmp_path, BASE)))
    names = [t.name for t in trials]
    pre = [t for t in trials if t.is_pretraining]
    assert [t.name for t in pre] == ["bootcamp-avoidance-gnn-s1", "bootcamp-avoidance-gnn-s2",
                                     "bootcamp-partially-ordered-gnn-s1",
                                     "bootcamp-partially-ordered-gnn-s2"]
    assert names[:4] == [t.name for t in pre]
    assert len(trials) == 4 + 2 * 3 * 2 and len(set(names)) == len(names)
    dependants = {t.name: t.pretrained_from for t in trials if t.pretrained_from}
    assert dependants == {
        "letterworld-avoidance-gnn-pre-s1": "bootcamp-avoidance-gnn-s1",
        "letterworld-avoidance-gnn-pre-s2": "bootcamp-avoidance-gnn-s2",
        "letterworld-partially-ordered-gnn-pre-s1": "bootcamp-partially-ordered-gnn-s1",
        "letterworld-partially-ordered-gnn-pre-s2": "bootcamp-partially-ordered-gnn-s2"}
    assert {t.frames for t in trials if not t.is_pretraining} == {10_000}
    assert {t.frames for t in pre} == {5_000}
    evaluation = trials[-1].evaluation
    assert evaluation.splits == ("iid", "depth") and evaluation.episodes == 7
    assert evaluation.files() == ["eval-iid-train.json", "eval-depth-train.json"]
    assert all(t.evaluation is None for t in pre)


def test_scale_and_overrides_merge_into_the_file(tmp_path):
    exp = load_experiment(write(tmp_path, BASE), scale="small",
                          overrides={"evaluation": {"episodes": 3}})
    assert exp.name == "exp-small" and exp.seeds == (5,)
    trials = expand(exp)
    assert {t.seed for t in trials} == {5}
    assert {t.frames for t in trials if not t.is_pretraining} == {2_048}
    assert {t.frames for t in trials if t.is_pretraining} == {1_024}
    assert trials[-1].evaluation.episodes == 3 and trials[-1].evaluation.splits == ("iid", "depth")


def test_shared_pretraining_and_per_method_overrides(tmp_path):
    text = BASE.replace("frames = 5_000", "frames = 5_000\nper_seed = false") + """
[ppo]
lr = 0.001
[overrides.myopic]
frames = 4_096
ppo = { epochs = 2 }
env_options = { timeout = 20 }
"""
    trials = expand(load_experiment(write(tmp_path, text)))
    pre = [t for t in trials if t.is_pretraining]
    assert [t.name for t in pre] == ["bootcamp-avoidance-gnn-s1",
                                     "bootcamp-partially-ordered-gnn-s1"]
    assert {t.pretrained_from for t in trials if t.method == "gnn-pre"} == {
        "bootcamp-avoidance-gnn-s1", "bootcamp-partially-ordered-gnn-s1"}
    myopic = next(t for t in trials if t.method == "myopic")
    gnn = next(t for t in trials if t.method == "gnn")
    assert myopic.frames == 4_096 and myopic.ppo == {"lr": 0.001, "epochs": 2}
    assert myopic.env_options == {"timeout": 20} and gnn.env_options == {}
    config = myopic.config(tmp_path / "run")
    assert config.ppo.lr == 0.001 and config.ppo.epochs == 2 and config.frames == 4_096
    assert config.threads == 1 and not config.progress_bar and not config.tensorboard


def test_an_encoder_s_own_pretraining_settings_override_the_shared_ones(tmp_path):
    text = BASE.replace("methods = [\"gnn\", \"gnn-pre\", \"myopic\"]",
                        "methods = [\"gnn-pre\", \"gru-pre\"]") + """
[pretraining.ppo]
lr = 0.001
[pretraining.encoders.gru]
frames = 40_000
ppo = { epochs = 4 }
"""
    pre = {t.name: t for t in expand(load_experiment(write(tmp_path, text))) if t.is_pretraining}
    gnn, gru = pre["bootcamp-avoidance-gnn-s1"], pre["bootcamp-avoidance-gru-s1"]
    assert (gnn.frames, gnn.ppo) == (5_000, {"lr": 0.001})
    assert (gru.frames, gru.ppo) == (40_000, {"lr": 0.001, "epochs": 4})
    scaled = expand(load_experiment(EXPERIMENTS / "fig4.toml", "local"))
    frames = {t.method: t.frames for t in scaled if t.is_pretraining}
    assert frames == {"gnn": 300_000, "gru": 4_000_000}


VARIANTS = """
env = "letterworld"
tasks = ["avoidance"]
methods = ["gnn", "gnn-right-nesting", "gnn-pre", "gnn-pre-right-nesting"]
seeds = 1
frames = 10_000
[train]
model = { init = "unit-rows" }
[pretraining]
frames = 5_000
[variants.gnn-right-nesting]
method = "gnn"
train = { model = { nesting = "right" } }
[variants.gnn-pre-right-nesting]
method = "gnn-pre"
train = { model = { nesting = "right" } }
pretraining = { frames = 6_000, train = { model = { nesting = "right" } } }
[overrides.gnn-right-nesting]
frames = 4_096
"""


def test_variants_are_methods_under_a_name_of_their_own_with_settings_of_their_own(tmp_path):
    exp = load_experiment(write(tmp_path, VARIANTS))
    trials = {t.name: t for t in expand(exp)}
    assert list(trials) == [
        "bootcamp-avoidance-gnn-s1", "bootcamp-avoidance-gnn-right-nesting-s1",
        "letterworld-avoidance-gnn-s1", "letterworld-avoidance-gnn-right-nesting-s1",
        "letterworld-avoidance-gnn-pre-s1", "letterworld-avoidance-gnn-pre-right-nesting-s1"]
    right = trials["letterworld-avoidance-gnn-right-nesting-s1"]
    assert (right.method, right.frames) == ("gnn", 4_096)
    assert right.train["model"] == {"init": "unit-rows", "nesting": "right"}  # merged
    assert right.config(tmp_path / "r").model["nesting"] == "right"
    assert trials["letterworld-avoidance-gnn-s1"].train["model"] == {"init": "unit-rows"}
    pre = trials["letterworld-avoidance-gnn-pre-right-nesting-s1"]
    assert pre.method == "gnn-pre"
    assert pre.pretrained_from == "bootcamp-avoidance-gnn-right-nesting-s1"
    boot = trials["bootcamp-avoidance-gnn-right-nesting-s1"]
    assert (boot.method, boot.frames, boot.train["model"]["nesting"]) == ("gnn", 6_000, "right")
    assert trials["bootcamp-avoidance-gnn-s1"].frames == 5_000
    assert trials["letterworld-avoidance-gnn-pre-s1"].pretrained_from == \
        "bootcamp-avoidance-gnn-s1"


def test_a_variant_or_an_override_may_have_more_seeds_than_the_file(tmp_path):
    text = ("env = 'letterworld'\nmethods = ['gnn', 'myopic', 'gnn-wide']\nseeds = 2\n"
            "frames = 10\n[overrides.myopic]\nseeds = [7]\n"
            "[variants.gnn-wide]\nmethod = 'gnn'\nseeds = 3\n")
    names = [t.name for t in expand(load_experiment(write(tmp_path, text)))]
    assert names == [*(f"letterworld-avoidance-gnn-s{s}" for s in (1, 2)),
                     "letterworld-avoidance-myopic-s7",
                     *(f"letterworld-avoidance-gnn-wide-s{s}" for s in (1, 2, 3))]
    bad = text.replace("seeds = 3", "seeds = 0")
    with pytest.raises(ValueError, match=r"variants\.gnn-wide\.seeds must be a positive"):
        load_experiment(write(tmp_path, bad))


@pytest.mark.parametrize("variant, message", [
    ("[variants.gnn]\nmethod = 'gnn'\n", "variant 'gnn' has the name of a method"),
    ("[variants.Gnn_Right]\nmethod = 'gnn'\n", "must be lower-case words joined by '-'"),
    ("[variants.gnn-x]\ntrain = {}\n", "[variants.gnn-x] needs method"),
    ("[variants.gnn-x]\nmethod = 'gnx'\n", "unknown method of [variants.gnn-x] 'gnx'"),
    ("[variants.gnn-x]\nmethod = 'gnn'\nframez = 3\n", "unknown key(s) ['framez']"),
    ("[variants.gnn-x]\nmethod = 'gnn'\npretraining = { frames = 3 }\n",
     "'gnn' loads no pretrained module"),
])
def test_bad_variants_say_what_is_wrong(tmp_path, variant, message):
    text = "env = 'letterworld'\nmethods = ['gnn']\nframes = 10\n" + variant
    with pytest.raises(ValueError) as err:
        load_experiment(write(tmp_path, text))
    assert message in str(err.value)


@pytest.mark.parametrize("text, message", [
    ("env = 'letterworld'\nmethods = ['gnn']\nframes = 10\nframez = 3\n",
     "unknown key(s) ['framez']"),
    ("env = 'letterworld'\nmethods = ['gnx']\nframes = 10\n", "unknown method 'gnx'"),
    ("env = 'letterworld'\nmethods = ['gnn-pre']\nframes = 10\n", "needs a [pretraining] table"),
    ("env = 'letterworld'\nmethods = ['gnn']\nframes = -1\n", "frames must be a positive"),
    ("env = 'letterworld'\nmethods = ['gnn']\nframes = 10\nseeds = [1, 1]\n", "distinct"),
    ("env = 'letterworld'\nmethods = ['gnn']\nframes = 10\n[ppo]\nlrr = 1.0\n", "lrr"),
    ("env = 'letterworld'\nmethods = ['gnn']\nframes = 10\n[evaluation]\nsplits = ['deep']\n",
     "unknown evaluation split 'deep'"),
    ("env = 'letterworld'\nmethods = ['gnn']\nframes = 10\n[overrides.myopic]\nframes = 3\n",
     "unknown method in [overrides] 'myopic'"),
    ("env = 'letterworld'\nmethods = ['gnn-pre']\nframes = 10\n[pretraining]\nframes = 5\n"
     "[pretraining.encoders.gnx]\nframes = 3\n", "unknown encoder in [pretraining.encoders] 'gnx'"),
    ("env = 'letterworld'\nmethods = ['gnn-pre']\nframes = 10\n[pretraining]\nframes = 5\n"
     "[pretraining.encoders.gru]\nframez = 3\n", "unknown key(s) ['framez']"),
])
def test_bad_files_say_what_is_wrong(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as err:
        load_experiment(path)
    assert str(path) in str(err.value) and message in str(err.value)


def test_syntax_error_shows_line_column_and_caret(tmp_path):
    path = write(tmp_path, "env = 'letterworld'\nmethods = [gnn]\n")
    with pytest.raises(ValueError) as err:
        load_experiment(path)
    lines = str(err.value).splitlines()
    assert lines[0].startswith(f"{path}:2:12: ")
    assert lines[1] == "  methods = [gnn]" and lines[2] == "  " + " " * 11 + "^"


def test_unknown_scale_lists_the_file_s_scales(tmp_path):
    with pytest.raises(ValueError, match="no scale 'huge'; the file defines: small"):
        load_experiment(write(tmp_path, BASE), scale="huge")


@pytest.mark.parametrize("name, trials", [
    ("fig3", 2 * 6 * 30), ("fig4", 2 * 5 * 30 + 2 * 2 * 30), ("table1", 2 * 5 * 30 + 2 * 30),
    ("fig5", 4 * 30 + 30), ("doors", 2 * 10), ("ablations", 9 * 3 + 3 * 3),
    ("zones-ablations", 1 * 2 + 12 * 3 + 2 * 3), ("infinite", 2 * 3), ("generalisation", 5 * 3)])
def test_shipped_experiments_load_at_every_scale(name, trials):
    path = EXPERIMENTS / f"{name}.toml"
    full = load_experiment(path)
    assert len(expand(full)) == trials
    for scale in ("local", "smoke") + (("calibrated",) if name == "fig5" else ()):
        scaled = expand(load_experiment(path, scale))
        assert 0 < len(scaled) <= trials
        assert max(t.frames for t in scaled) <= max(t.frames for t in expand(full))
