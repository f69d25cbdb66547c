"""Deprecated alias of :mod:`ltlcore.automata.hoa` (moved in 0.2; the alias goes in 0.3)."""

import sys
import warnings

from .automata import hoa as _moved

warnings.warn("ltlcore.hoa moved to ltlcore.automata.hoa; import it from there "
              "(or the public names from ltlcore)", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _moved
