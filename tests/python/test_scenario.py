"""Scenario: from_file, from_dict (same keys, defaults and checks as YAML), resolved, to_yaml,
and InputError."""
import pytest

import ripsnav
from conftest import preset

SMALL = {
    "dim": 2,
    "map": {"builtin": "thesis-free", "seed": 1},
    "radius": 10,
    "delta": 1.5,
    "robots": {"count": 12, "radius": 1.0, "start": [0, 0], "seed": 3, "density": 8},
    "goal": {"position": [150, 250], "radius": "auto"},
    "planner": {"pushes": "auto", "motion": "concurrent"},
    "max_steps": 40,
}

SMALL_YAML = """dim: 2
map: {builtin: thesis-free, seed: 1}
radius: 10
delta: 1.5
robots: {count: 12, radius: 1.0, start: [0, 0], seed: 3, density: 8}
goal: {position: [150, 250], radius: auto}
planner: {pushes: auto, motion: concurrent}
max_steps: 40
"""


def test_from_dict_equals_from_file(tmp_path):
    f = tmp_path / "small.yaml"
    f.write_text(SMALL_YAML)
    a = ripsnav.Scenario.from_dict(SMALL)
    b = ripsnav.Scenario.from_file(str(f))
    assert a == b
    # The same YAML under the header line, which names the file.
    assert a.to_yaml().split("\n", 1)[1] == b.to_yaml().split("\n", 1)[1]
    assert a.to_yaml().startswith("# <dict> with every default filled in\n")
    assert (a.dim, a.mode, a.robots, a.seed) == (2, "centralized", 12, 3)
    assert a.file == "<dict>" and b.name == "small"


def test_defaults_come_from_the_parser():
    s = ripsnav.Scenario.from_dict({"dim": 2, "map": {"builtin": "thesis-free"}, "robots": {"count": 5}})
    r = s.resolved()
    # The built-in frame's defaults (README, Scenario files), as a file without these keys gets.
    assert r["radius"] == 10.0 and r["delta"] == 1.5
    assert r["robots"]["start"] == [0.0, 0.0] and r["goal"]["position"] == [150.0, 250.0]
    assert r["goal"]["radius"] == "auto" and r["heuristic"] == "geodesic"
    assert r["max_steps"] == 5000 and r["planner"]["max_candidates"] == 64


def test_resolved_round_trips_and_numpy_values():
    import numpy as np
    s = ripsnav.Scenario.from_file(preset("thesis-dense.yaml"))
    assert ripsnav.Scenario.from_dict(s.resolved()) == s
    d = dict(SMALL, robots=dict(SMALL["robots"], count=np.int64(12), start=np.array([0.0, 0.0])))
    assert ripsnav.Scenario.from_dict(d) == ripsnav.Scenario.from_dict(SMALL)


def test_default_is_the_cli_preset():
    s = ripsnav.Scenario.default()
    assert (s.name, s.robots, s.dim) == ("thesis-dense", 35, 2)


@pytest.mark.parametrize("change, message", [
    ({"robots": {"cout": 3}},
     "<dict>: unknown key 'robots.cout'; expected one of: count positions radius start seed "
     "density max_speed"),
    ({"robots": {"count": 0}}, "<dict>: robots.count: expected an integer in [1, 1000000], got '0'"),
    ({"radius": "10"}, "<dict>: radius: expected a finite number, got the quoted string '10'"),
    ({"planner": {"eta": 2.0}}, "<dict>: planner.eta: expected a number in (0, 1), got '2.0'"),
    ({"heuristic": "manhattan"},
     "<dict>: heuristic: expected one of geodesic euclidean, got 'manhattan'"),
    ({"robots": {"count": 5, "start": [0, 0, 0]}},
     "<dict>: robots.start: expected a list of 2 numbers, got a list of 3"),
    ({"events": [{"fail": {"step": 1, "robots": [3, 3]}}]},
     "<dict>: events[0].fail.robots: robot 3 is listed twice"),
])
def test_from_dict_errors_name_the_key_path(change, message):
    d = dict(SMALL)
    d.update(change)
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Scenario.from_dict(d)
    assert str(e.value) == message
    assert isinstance(e.value, ValueError)
    assert (e.value.file, e.value.line, e.value.column) == ("<dict>", 0, 0)
    assert e.value.message == message[len("<dict>: "):]


def test_from_dict_type_errors():
    with pytest.raises(TypeError):
        ripsnav.Scenario.from_dict([1, 2])
    with pytest.raises(TypeError):
        ripsnav.Scenario.from_dict({"dim": object()})


def test_from_file_error_is_the_cli_message(tmp_path, cli):
    f = tmp_path / "bad.yaml"
    f.write_text(SMALL_YAML.replace("count: 12", "count: -4"))
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Scenario.from_file(str(f))
    assert (e.value.file, e.value.line, e.value.column) == (str(f), 5, 17)
    code, _, err = cli("validate", f)
    assert code == 2
    assert err == str(e.value) + "\n"


def test_missing_file():
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Scenario.from_file("/nonexistent/s.yaml")
    assert e.value.file == "/nonexistent/s.yaml"
