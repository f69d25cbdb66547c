"""Shared by the benchmarks: each owns one marked section of docs/performance.md."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PERFORMANCE = ROOT / "docs" / "performance.md"


def replace_section(name: str, body: str, doc: Path = PERFORMANCE) -> None:
    """Put ``body`` between ``<!-- bench:NAME -->`` markers (appended if absent), atomically."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from ltlrl.experiments.report import replace_section as replace_marked

    if not doc.exists():
        doc.parent.mkdir(parents=True, exist_ok=True)
        doc.write_text("# Performance\n")
    replace_marked(doc, f"bench:{name}", body)


RESULTS = ROOT / "docs" / "results.md"


def publish(name: str, title: str, text: str, write: bool, doc: Path = PERFORMANCE) -> None:
    """Print a benchmark's ``text``; with ``write``, also make it section ``name`` of ``doc``
    under ``title``."""
    print(text)
    if write:
        script = Path(sys.argv[0]).name
        replace_section(name, f"### {title} (bench/{script})\n\n{text}", doc)
