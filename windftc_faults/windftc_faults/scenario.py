"""The scenario loader lives in :mod:`windftc_interfaces.scenario` (below every package that reads
scenarios); this name is an alias of that module for scripts written against it."""
import sys

from windftc_interfaces import scenario as _scenario

sys.modules[__name__] = _scenario
