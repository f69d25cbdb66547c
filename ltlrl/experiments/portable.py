"""Committed results carry no machine path: what a sweep records or adopts, and older folders.

A run's ``config.json`` stores its paths relative to the run's parent folder
(:func:`ltlrl.training.runfiles.relative_paths`); a trial's record names the results it was
adopted from relative to the sweep's root. Results recorded before that are rewritten once:

    python -m ltlrl.experiments.portable results/
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

from ..atomic_write import atomic_output
from ..training.runfiles import relative_paths

CLONE_FOLDERS = ("runs", "results")   # a path below the working copy starts at one of these


def committed_text(name: str, text: str) -> str:
    """A trial's result file ``name`` as it is committed: a config.json's paths relative."""
    if name != "config.json":
        return text
    return json.dumps(relative_paths(json.loads(text)), indent=2, sort_keys=True) + "\n"


def source_path(source: Path, root: Path) -> str:
    """Where a trial's results or run were adopted from, relative to the sweep's ``root``."""
    return os.path.relpath(Path(source).resolve(), Path(root).resolve())


def below_clone(path: str) -> str:
    """An absolute path of another machine's working copy, from its ``runs/`` or ``results/``
    folder on (else the last part): what an older file recorded, without the machine's part."""
    parts = Path(path).parts
    start = next((i for i, part in enumerate(parts) if part in CLONE_FOLDERS), len(parts) - 1)
    return str(Path(*parts[start:]))


def _portable(value: Any) -> Any:
    """``value`` (parsed JSON) with every absolute path in it, key or string, made relative."""
    if isinstance(value, str):
        return below_clone(value) if os.path.isabs(value) else value
    if isinstance(value, list):
        return [_portable(v) for v in value]
    if isinstance(value, dict):
        return {_portable(k): _portable(v) for k, v in value.items()}
    return value


def rewrite(folder: Path) -> list[Path]:
    """Rewrite each JSON file under ``folder`` that holds an absolute path (keys, order and
    layout kept); the files changed."""
    changed = []
    for path in sorted(Path(folder).rglob("*.json")):
        text = path.read_text()
        data = json.loads(text)
        fixed = _portable(relative_paths(data) if path.name == "config.json" else data)
        if fixed == data:
            continue
        sort = path.name == "config.json"        # written with sorted keys (runfiles)
        new = json.dumps(fixed, indent=2, sort_keys=sort) + ("\n" if text.endswith("\n") else "")
        with atomic_output(path) as tmp:
            tmp.write_text(new)
        changed.append(path)
    return changed


def main(argv: list[str] | None = None) -> int:
    """``python -m ltlrl.experiments.portable FOLDER...``: rewrite results recorded before."""
    parser = argparse.ArgumentParser(prog="python -m ltlrl.experiments.portable",
                                     description=main.__doc__)
    parser.add_argument("folders", nargs="+", type=Path, help="results folders")
    args = parser.parse_args(argv)
    changed = [p for folder in args.folders for p in rewrite(folder)]
    print(f"rewrote {len(changed)} files")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
