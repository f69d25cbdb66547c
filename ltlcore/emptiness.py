"""Deprecated alias of :mod:`ltlcore.automata.emptiness` (moved in 0.2; the alias goes in 0.3)."""

import sys
import warnings

from .automata import emptiness as _moved

warnings.warn("ltlcore.emptiness moved to ltlcore.automata.emptiness; import it from there "
              "(or the public names from ltlcore)", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _moved
