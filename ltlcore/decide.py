"""Deprecated alias of :mod:`ltlcore.automata.decide` (moved in 0.2; the alias goes in 0.3)."""

import sys
import warnings

from .automata import decide as _moved

warnings.warn("ltlcore.decide moved to ltlcore.automata.decide; import it from there "
              "(or the public names from ltlcore)", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _moved
