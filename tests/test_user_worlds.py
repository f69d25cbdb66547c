"""Your own gymnasium env through every command: ``register_world`` and the worked example of
docs/environments.md, run as written (register, train and evaluate from the CLI, predict)."""

import re
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

import ltlrl
from ltlrl.envs import registry
from ltlrl.errors import UserError

DOC = Path(__file__).resolve().parent.parent / "docs" / "environments.md"
SECTION = "## Your own world, end to end"


def _blocks() -> tuple[str, list[str], str]:
    """The example's module file, its shell commands and its Python session."""
    section = DOC.read_text().split(SECTION, 1)[1].split("\n## ", 1)[0]
    module, session = re.findall(r"```python\n(.*?)```", section, re.S)
    shell = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    return module, shell.strip().splitlines(), session


def _run(args: list[str], cwd: Path) -> str:
    done = subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_worked_example_registers_trains_evaluates_and_predicts(tmp_path: Path) -> None:
    module, commands, session = _blocks()
    (tmp_path / "cartpole_world.py").write_text(module)
    outputs = []
    for line in commands:
        argv = line.split()
        assert argv[0] == "ltlrl"
        outputs.append(_run([sys.executable, "-m", "ltlrl.cli", *argv[1:]], tmp_path))
    assert "trained 4,096 frames in 2 updates -> runs/cartpole" in outputs[0]
    assert "10 episodes per run" in outputs[1] and "runs/cartpole" in outputs[1]
    config = (tmp_path / "runs" / "cartpole" / "config.json").read_text()
    assert '"world_module": "cartpole_world"' in config and '"env": "cartpole"' in config
    printed = _run([sys.executable, "-c", session], tmp_path)
    assert re.fullmatch(r"(F left|F right|F\(left & F right\)) (not )?satisfied\n", printed)
    # here (another folder, where the module is not) the run says which module it needs
    with pytest.raises(UserError, match="world 'cartpole' is registered by module "
                                        "'cartpole_world': cannot import"):
        ltlrl.load(tmp_path / "runs" / "cartpole")


def _side(env: gym.Env, action: int) -> set[str]:
    return {"right"} if env.unwrapped.state[0] > 0.1 else set()


@pytest.fixture
def cart_world():
    """A world registered from a callable in this process, removed again afterwards."""
    spec = ltlrl.register_world("test-cart", lambda **kw: gym.make("CartPole-v1", **kw),
                                _side, ("right",), tasks="F right", timeout=30,
                                discount=0.9, num_envs=2)
    yield spec
    registry._WORLDS.pop(spec.name)
    for env_id in (spec.env_id, spec.bare_id):
        del gym.registry[env_id]


def test_a_registered_world_is_a_gymnasium_id_and_a_config_env(cart_world) -> None:
    env = gym.make("ltlrl/test-cart-v0")
    obs, info = env.reset(seed=0)
    assert obs["obs"].shape == (4,) and str(info["task"]) == "F right"
    config = ltlrl.make_config("test-cart", frames=64, progress_bar=False)
    assert config.num_envs == 2 and config.ppo.discount == 0.9
    assert config.world_module == __name__ and config.env_tasks is None
    assert "no table for 'test-cart'" in config.preset


def test_the_env_module_follows_the_observation_space(cart_world) -> None:
    from ltlrl.training.factories import make_envs, make_model
    config = ltlrl.make_config("test-cart", frames=64, progress_bar=False)
    envs = make_envs(config, 0)
    model = make_model(config, envs)
    obs, _ = envs.reset(seed=0)
    actions, _ = model.predict(obs)
    envs.close()
    assert model.env_kind == "mlp" and actions.shape == (2,)
    assert np.isin(actions, [0, 1]).all()


@pytest.mark.parametrize("kwargs,says", [
    ({"name": "letterworld"}, "is a built-in world"),
    ({"name": "two words"}, "without '/' or spaces"),
    ({"timeout": 0}, "timeout must be a positive int"),
    ({"propositions": ()}, "at least one proposition"),
    ({"tasks": "F left"}, "cannot produce"),
    ({"env": "NoSuchEnv-v9"}, "gymnasium cannot make env 'NoSuchEnv-v9'"),
])
def test_bad_registrations_say_what_is_wrong(kwargs, says) -> None:
    args = {"name": "bad-world", "env": "CartPole-v1", "labeller": _side,
            "propositions": ("right",), "tasks": "F right", "timeout": 10, **kwargs}
    with pytest.raises(UserError, match=says):
        ltlrl.register_world(**args)
    assert "bad-world" not in registry.WORLDS


def test_an_unknown_env_names_the_valid_ones_and_the_way_to_add_one() -> None:
    with pytest.raises(UserError, match="valid: letterworld, zones, doors, bootcamp, or a world "
                                        "registered with ltlrl.register_world"):
        ltlrl.make_config("cartpole")


class _Width(torch.nn.Module):
    """A user's env module: the observation's sign, flattened."""

    def __init__(self, space: gym.spaces.Box) -> None:
        super().__init__()
        self.output_dim = int(np.prod(space.shape))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.sign(obs.flatten(1))


def signs(space: gym.spaces.Box) -> torch.nn.Module:
    return _Width(space)


def test_a_user_env_module_is_named_by_module_and_function(cart_world) -> None:
    from ltlrl.training.factories import make_envs, make_model
    config = ltlrl.make_config("test-cart", frames=64, progress_bar=False,
                               model={"env_module": f"{__name__}:signs"})
    envs = make_envs(config, 0)
    model = make_model(config, envs)
    envs.close()
    assert isinstance(model.env_module, _Width) and model.env_module.output_dim == 4
    bad = ltlrl.make_config("test-cart", frames=64, model={"env_module": f"{__name__}:nothing"})
    with pytest.raises(UserError, match="has no function 'nothing'"):
        make_model(bad, make_envs(bad, 0))
