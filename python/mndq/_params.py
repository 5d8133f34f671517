"""The task parameters as keywords (common/env/params.h's lists, one definition)."""
import difflib

from . import _mndq

# name -> (type, default, help), in the order of common/env/params.h.
PARAMETERS = {name: (kind, default, help)
              for name, kind, default, help in _mndq.parameter_table()}


def check_names(where, params):
    """Refuses, naming the nearest known one, a keyword that is no parameter."""
    for name in params:
        if name not in PARAMETERS:
            near = difflib.get_close_matches(name, PARAMETERS, n=1)
            hint = f" (did you mean '{near[0]}'?)" if near else ""
            raise TypeError(f"{where}: unknown parameter '{name}'{hint}; "
                            f"mndq.PARAMETERS lists them")


def check_seed(seed):
    """None, or an int in [0, 2^64) (numpy integers too): the seed of a random stream."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not hasattr(seed, "__index__"):
        raise TypeError(f"seed={seed!r}: must be an int (or None)")
    value = seed.__index__()
    if not 0 <= value < 1 << 64:
        raise ValueError(f"seed={value}: must be in [0, 2^64)")
    return value
