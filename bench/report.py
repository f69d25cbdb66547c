"""Shared by the benchmarks: each owns one marked section of docs/performance.md."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

PERFORMANCE = Path(__file__).resolve().parent.parent / "docs" / "performance.md"


def replace_section(name: str, body: str, doc: Path = PERFORMANCE) -> None:
    """Put ``body`` between ``<!-- bench:NAME -->`` markers (appending them if absent), atomically."""
    begin, end = f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"
    block = f"{begin}\n{body.strip()}\n{end}"
    old = doc.read_text() if doc.exists() else "# Performance\n"
    if begin in old and end in old:
        new = old[:old.index(begin)] + block + old[old.index(end) + len(end):]
    else:
        new = old.rstrip("\n") + "\n\n" + block + "\n"
    doc.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=doc.parent, prefix=f".{doc.stem}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(new)
        os.chmod(tmp, 0o644)
        os.replace(tmp, doc)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
