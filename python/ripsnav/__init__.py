"""ripsnav from Python: scenarios, missions, worlds, the Rips complex and the certificate.

The compiled part (ripsnav._ripsnav) wraps the C++ library's mission API; this package adds the
parts that need no C++: Scenario.from_dict, Mission, Summary, read_run and render.

    import ripsnav
    s = ripsnav.Scenario.from_dict({"dim": 2, "map": {"builtin": "thesis-free"},
                                    "robots": {"count": 20}})
    m = ripsnav.Mission(s)
    summary = m.run()
    print(summary.status, summary.steps, m.positions.shape)
"""
from ._ripsnav import (InputError, InternalError, Scenario, StepResult, World, __version__, builtin_maps,
                       certify, certify_step, complex)
from ._scenario import load_world, scenario_from_dict as _from_dict
from ._mission import Mission, Summary
from ._run import read_run, render

__all__ = [
    "InputError", "InternalError", "Scenario", "Mission", "StepResult", "Summary", "World",
    "load_world", "builtin_maps", "complex", "certify", "certify_step", "read_run", "render",
    "__version__",
]

Scenario.from_dict = staticmethod(_from_dict)
Scenario.from_dict.__doc__ = _from_dict.__doc__


def _scenario_world(self):
    """The scenario's world (its map section with every loader option), as a World."""
    from ._ripsnav import _scenario_world as load
    return load(self)


Scenario.world = _scenario_world
