"""Where the published-formula corpus lives: ``../shared/data/ltl-corpus`` beside the checkout
(as in development and CI), or the folder named by ``LTL_CORPUS``."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CORPUS = Path(os.environ.get("LTL_CORPUS", ROOT.parent / "shared" / "data" / "ltl-corpus"))

needs_corpus = pytest.mark.skipif(
    not (CORPUS / "formulas.tsv").is_file(),
    reason=f"the LTL corpus is not at {CORPUS} (set LTL_CORPUS to its folder)")
