"""Where the shipped artefacts are and what ``shipped:<name>`` names: the lookup only.

Training (configs, factories, checkpoints) needs it low down, so it imports nothing of
``ltlrl`` but the errors; making and remaking artefacts, which sit on top of ``load_run``, is
:mod:`ltlrl.shipped`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .errors import UserError

DATA = Path(__file__).parent / "data"
MODULES = DATA / "pretrained"
POLICIES = DATA / "policies"
PREFIX = "shipped:"
# Worlds whose propositions are the ones the shipped modules were pretrained with (a-l).
MODULE_ENVS = ("letterworld",)


def module_name(encoder: str, family: str) -> str:
    """The shipped name of the module for ``encoder`` pretrained on ``family`` tasks."""
    return f"{encoder}-{family}"


def shipped_modules() -> dict[str, Path]:
    """Every shipped LTL module by name (``gnn-avoidance`` ...)."""
    return {p.stem: p for p in sorted(MODULES.glob("*.pt"))}


def shipped_policies() -> dict[str, Path]:
    """Every shipped policy (a run directory) by name."""
    return {p.name: p for p in sorted(POLICIES.iterdir()) if (p / "model.pt").is_file()} \
        if POLICIES.is_dir() else {}


def card(name: str) -> dict[str, Any]:
    """The card of a shipped module or policy: what made it and how well it did."""
    if name in shipped_modules():
        return json.loads(MODULES.joinpath(f"{name}.json").read_text())
    if name in shipped_policies():
        return json.loads(POLICIES.joinpath(name, "card.json").read_text())
    raise UserError(f"no shipped artefact {name!r}; {_available()}")


def _available() -> str:
    return (f"shipped modules: {', '.join(shipped_modules()) or 'none'}; "
            f"shipped policies: {', '.join(shipped_policies()) or 'none'}")


def is_shipped(ref: str | Path) -> bool:
    """Whether ``ref`` names a shipped artefact (``shipped:<name>``) rather than a path."""
    return str(ref).startswith(PREFIX)


def resolve(ref: str | Path) -> Path:
    """The file or directory that ``ref`` names: ``shipped:<name>`` is looked up in the
    package, anything else is returned as a path."""
    if not is_shipped(ref):
        return Path(ref)
    name = str(ref)[len(PREFIX):]
    found = {**shipped_modules(), **shipped_policies()}.get(name)
    if found is None:
        raise UserError(f"no shipped artefact {name!r}; {_available()}")
    return found


def default_module(env: str, family: str | None, encoder: str) -> str | None:
    """``shipped:<encoder>-<family>`` when one ships that fits ``env``'s propositions, else None."""
    if env not in MODULE_ENVS or family is None:
        return None
    name = module_name(encoder, family)
    return PREFIX + name if name in shipped_modules() else None
