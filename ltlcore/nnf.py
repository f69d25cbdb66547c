"""Deprecated alias of :mod:`ltlcore.automata.nnf` (moved in 0.2; the alias goes in 0.3)."""

import sys
import warnings

from .automata import nnf as _moved

warnings.warn("ltlcore.nnf moved to ltlcore.automata.nnf; import it from there "
              "(or the public names from ltlcore)", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _moved
