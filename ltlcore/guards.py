"""Deprecated alias of :mod:`ltlcore.automata.guards` (moved in 0.2; the alias goes in 0.3)."""

import sys
import warnings

from .automata import guards as _moved

warnings.warn("ltlcore.guards moved to ltlcore.automata.guards; import it from there "
              "(or the public names from ltlcore)", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _moved
