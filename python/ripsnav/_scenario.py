"""Scenario.from_dict: a dict written as the YAML the scenario parser reads, so that it takes the
same keys, defaults and validation as a scenario file; errors name the key path."""
import math
import numbers
import re

import os

from . import _ripsnav
from ._ripsnav import Scenario

# Strings that YAML reads back as the same plain string (no number, null or flow syntax).
_PLAIN = re.compile(r"[A-Za-z_/.][A-Za-z0-9_./-]*\Z")
_YAML_WORDS = {"null", "Null", "NULL", "~", "true", "True", "TRUE", "false", "False", "FALSE",
               "yes", "Yes", "YES", "no", "No", "NO", "on", "On", "ON", "off", "Off", "OFF",
               ".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"}


def _text(s):
    if _PLAIN.match(s) and s not in _YAML_WORDS:
        return s
    return "'" + s.replace("'", "''") + "'"


def _yaml(v):
    """One value in YAML flow syntax. A Python str is always a string (quoted when it would read
    as anything else), so {'radius': '10'} is refused as it is in a file with radius: '10'."""
    if hasattr(v, "tolist") and not isinstance(v, (str, bytes)):
        v = v.tolist()  # numpy arrays and scalars
    if v is None:
        return "~"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        f = float(v)
        if math.isnan(f):
            return ".nan"
        if math.isinf(f):
            return ".inf" if f > 0 else "-.inf"
        return repr(f)
    if isinstance(v, str):
        return _text(v)
    if isinstance(v, dict):
        return "{" + ", ".join(_text(str(k)) + ": " + _yaml(x) for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_yaml(x) for x in v) + "]"
    raise TypeError("Scenario.from_dict: cannot write a value of type " + type(v).__name__)


def scenario_from_dict(d, name="<dict>"):
    """A Scenario from a dict with the keys of a scenario file (README, Scenario files): the same
    defaults and checks. Relative paths are relative to the current folder. InputError's message
    names the key path, e.g. "<dict>: robots.count: expected an integer in [1, 1000000], got 0";
    its line and column are 0 (a dict has none)."""
    if not isinstance(d, dict):
        raise TypeError("Scenario.from_dict: expected a dict, got " + type(d).__name__)
    return Scenario._from_text(_yaml(d) + "\n", name, False)


# The dimension of a map file by its extension (maps/scenario.hpp); world.json takes no options.
_FILE_DIM = {".map": 2, ".yaml": 2, ".yml": 2, ".off": 3, ".obj": 3, ".stl": 3, ".bt": 3, ".json": 2}


def load_world(map, seed=None, **options):
    """A World by name: a built-in map (builtin_maps(); `seed` defaults to 1) or a map file
    (.map .yaml .yml .off .obj .stl .json .bt). options are the keys of a scenario's map section
    for that format, with its checks: scale (built-in, ros), resolution and origin (movingai),
    unknown ("occupied" | "free": ros, octomap), bounds ({"min": [x, y, z], "max": [...]}: mesh,
    octomap). InputError names load_world and the key (map.resolution, ...)."""
    if not options:
        return _ripsnav._load_world(os.fspath(map), seed)
    map = os.fspath(map)
    dims = dict(_ripsnav.builtin_maps())
    if map in dims:
        section = {"builtin": map, **({} if seed is None else {"seed": seed}), **options}
        d = {"dim": dims[map], "map": section, "robots": {"count": 1}}
    else:
        if seed is not None:
            _ripsnav._load_world(map, seed)  # a file has no seed: InputError naming `seed`
        dim = _FILE_DIM.get(os.path.splitext(map)[1].lower())
        if dim is None:
            return _ripsnav._load_world(map, None)  # names the expected formats
        # A file map's scenario needs these keys; they do not touch the world.
        d = {"dim": dim, "map": {"file": os.path.abspath(map), **options}, "radius": 10,
             "robots": {"count": 1, "radius": 1, "start": [0] * dim},
             "goal": {"position": [0] * dim}}
    return scenario_from_dict(d, "load_world").world()
