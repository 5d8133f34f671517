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
