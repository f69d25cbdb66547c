"""The README's Layout block names every module of ltlrl in its folder, and no module that is
not there (docs/architecture.md draws the same layers)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _layout() -> dict[str, set[str]]:
    """Folder -> the ``*.py`` names the README's Layout block lists for it."""
    text = (ROOT / "README.md").read_text()
    block = text.split("## Layout", 1)[1].split("```", 2)[1]
    listed: dict[str, set[str]] = {}
    folder = ""
    for line in block.splitlines():
        if line[:1].strip():
            folder = line.split()[0]
        listed.setdefault(folder, set()).update(re.findall(r"\b([a-z_0-9]+\.py)\b", line))
    return listed


def test_readme_layout_lists_every_ltlrl_module() -> None:
    listed = _layout()
    for package in ["ltlrl", *(p.name for p in (ROOT / "ltlrl").iterdir()
                               if (p / "__init__.py").is_file() and p.name != "commands")]:
        folder = ROOT / package if package == "ltlrl" else ROOT / "ltlrl" / package
        present = {p.name for p in folder.glob("*.py")} - {"__init__.py"}
        key = f"{folder.relative_to(ROOT)}/"
        assert listed.get(key, set()) == present, key
