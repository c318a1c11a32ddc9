"""Moved to ``chipsim.geometry.csg_json`` (the leaf geometry package that the generator and the
solvers share); this name stays so that old imports keep working: it *is* that module."""

import sys

from chipsim.geometry import csg_json as _moved

sys.modules[__name__] = _moved
