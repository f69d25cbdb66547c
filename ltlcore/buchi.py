"""Deprecated alias of :mod:`ltlcore.automata.buchi` (moved in 0.2; the alias goes in 0.3)."""

import sys
import warnings

from .automata import buchi as _moved

warnings.warn("ltlcore.buchi moved to ltlcore.automata.buchi; import it from there "
              "(or the public names from ltlcore)", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _moved
