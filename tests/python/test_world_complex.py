"""load_world / World, complex(), certify(), certify_step(), read_run(), render()."""
import json
import os

import numpy as np
import pytest

import ripsnav
from conftest import data

SQUARE = {"schema": 1, "dim": 2, "bounds": {"min": [0, 0], "max": [10, 10]},
          "obstacles": [{"polygon": [[4, 4], [6, 4], [6, 6], [4, 6]]}], "source": "test square"}


@pytest.fixture
def square(tmp_path):
    f = tmp_path / "square.json"
    f.write_text(json.dumps(SQUARE))
    return ripsnav.load_world(str(f))


def test_world_arrays(square):
    assert square.dim == 2 and square.source == "test square"
    assert np.array_equal(square.bounds, [[0, 0], [10, 10]]) and square.bounds.dtype == np.float64
    (ring,) = square.obstacles
    assert np.array_equal(ring, [[4, 4], [6, 4], [6, 6], [4, 6]]) and not ring.flags.writeable
    assert square.holes == [[]]


def test_world_tests_are_exact(square):
    assert square.fits([1, 1], 0.5)
    assert square.fits([3.5, 5], 0.5)       # exactly r from the obstacle: clean
    assert not square.fits([3.6, 5], 0.5)
    assert not square.fits([0.25, 5], 0.5)  # out of the bounds shrunk by r
    assert square.clear([1, 1], [9, 1], 0.5)
    assert not square.clear([1, 5], [9, 5], 0.5)
    assert square.clear([1, 3.5], [9, 3.5], 0.5)  # grazes at exactly r
    assert square.sees([1, 1], [9, 1]) and not square.sees([1, 1], [9, 9])
    assert square.sees([1, 4], [9, 4]) is False  # the boundary is obstacle
    assert square.free([1, 1]) and not square.free([5, 5]) and not square.free([4, 5])


def test_builtin_worlds():
    w2 = ripsnav.load_world("thesis-dense", seed=2)
    assert w2.dim == 2 and len(w2.obstacles) > 0
    w3 = ripsnav.load_world("3d-window")
    assert w3.dim == 3 and w3.obstacles.ndim == 3 and w3.obstacles.shape[1:] == (3, 3)
    assert w3.bounds.shape == (2, 3)
    s = ripsnav.Scenario.from_file(data("missions", "window3d.yaml"))
    assert np.array_equal(s.world().obstacles, w3.obstacles)


def test_world_errors(square):
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.load_world("nowhere")
    assert e.value.file == "load_world" and e.value.message.startswith("expected a built-in map (")
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.load_world(data("missions", "corridor_world.json"), seed=3)
    assert str(e.value) == ("seed: only built-in maps have a seed; '" +
                            data("missions", "corridor_world.json") + "' is a map file")
    with pytest.raises(ripsnav.InputError) as e:
        square.fits([1, 1, 1], 0.5)
    assert str(e.value) == "p: expected 2 coordinates"
    with pytest.raises(ripsnav.InputError):
        square.fits([1, 1], -1)


def test_complex_hand_built():
    c = ripsnav.complex([[0, 0], [1, 0], [5, 0]], 2.0, delta=0.5)
    assert c["simplices"] == [(0,), (1,), (2,), (0, 1)]
    assert c["edges"].tolist() == [[0, 1]] and c["edges"].dtype == np.int64
    assert c["triangles"].shape == (0, 3) and c["vertices"] == 3
    assert "frontier" not in c
    # One triangle: its three edges are fences, each with one virtual node outside; the goal
    # above picks one of the two upper edges, and its node is that fence's.
    t = ripsnav.complex([[0, 0], [4, 0], [2, 3]], 5.0, delta=0.5, goal=[2, 100])
    assert t["triangles"].tolist() == [[0, 1, 2]]
    assert [f["simplex"] for f in t["fences"]] == [[0, 1], [0, 2], [1, 2]]
    assert all(f["virtual_nodes"].shape == (1, 2) for f in t["fences"])
    assert t["fences"][0]["virtual_nodes"][0][1] < 0  # below the lower edge
    fr = t["frontier"]
    assert fr["simplex"] in ([0, 2], [1, 2])
    assert fr["node"].tolist() == t["fences"][1 if fr["simplex"] == [0, 2] else 2]["virtual_nodes"][0].tolist()


def test_complex_equals_cli(cli, tmp_path):
    rng = np.random.default_rng(5)
    pts = rng.uniform(0, 30, size=(40, 2))
    f = tmp_path / "pts.csv"
    f.write_text("x,y\n" + "".join("%r,%r\n" % (x, y) for x, y in pts))
    code, out, err = cli("complex", "--points", f, "--radius", 8, "--delta", 1, "--goal", "15,60",
                         "--map", "thesis-free", "--body-radius", 0.5)
    assert code == 0, err
    j = json.loads(out)
    c = ripsnav.complex(pts, 8.0, delta=1.0, goal=[15, 60], world=ripsnav.load_world("thesis-free"),
                        body_radius=0.5)
    assert [list(s) for s in c["simplices"]] == j["simplices"]
    assert [f["simplex"] for f in c["fences"]] == [f["simplex"] for f in j["fences"]]
    assert [f["virtual_nodes"].tolist() for f in c["fences"]] == [f["virtual_nodes"] for f in j["fences"]]
    assert c["frontier"]["simplex"] == j["frontier"]["simplex"]
    assert c["frontier"]["node"].tolist() == j["frontier"]["node"]
    assert c["sensing_edges"].tolist() == j["sensing_edges"]
    assert c["communication_edges"].tolist() == j["communication_edges"]


def test_complex_3d_and_errors():
    c = ripsnav.complex([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], 2.0, delta=0.5)
    assert c["tetrahedra"].tolist() == [[0, 1, 2, 3]] and c["dim"] == 3
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.complex([[0, 0, 0, 0]], 2.0)
    assert str(e.value) == "points: expected an array of shape (N, 2) or (N, 3)"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.complex([[0, 0]], 2.0, delta=1.0)
    assert e.value.file == "delta"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.complex([[0, np.nan]], 2.0)
    assert str(e.value) == "points: row 0: expected finite coordinates"


def test_certify_step_hand_built(square):
    before = np.array([[1.0, 1.0], [3.0, 1.0]])
    ok = ripsnav.certify_step(square, before, {"robot": [1], "from": [[3, 1]], "to": [[3, 2]],
                                               "t_start": [0], "t_end": [1]}, [[1, 1], [3, 2]], 10, 0.5)
    assert ok["ok"] and ok["kind"] is None
    fast = ripsnav.certify_step(square, before, {"robot": [1], "from": [[3, 1]], "to": [[3, 2]],
                                                 "t_start": [0], "t_end": [0.5]}, [[1, 1], [3, 2]], 10, 0.5)
    assert fast["kind"] == "SpeedExceeded" and fast["robots"] == [1]
    hit = ripsnav.certify_step(square, before, {"robot": [1], "from": [[3, 1]], "to": [[1.5, 1]],
                                                "t_start": [0], "t_end": [2]}, [[1, 1], [1.5, 1]], 10, 0.5)
    assert hit["kind"] == "Collision" and hit["robots"] == [0, 1]
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.certify_step(square, before, {"robot": [1]}, before, 10, 0.5)
    assert e.value.file == "moves"


def test_certify_and_read_run(cli, tmp_path):
    d = {"dim": 2, "map": {"builtin": "thesis-free"}, "robots": {"count": 10}, "max_steps": 20}
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(d), out=str(tmp_path / "r"))
    s = m.run()
    c = ripsnav.certify(str(tmp_path / "r"))
    code, out, _ = cli("check", tmp_path / "r")
    assert code == 0 and c["ok"] and c["line"] + "\n" == out
    assert c["steps"] == s.steps and c["robots"] == 10
    run = ripsnav.read_run(tmp_path / "r")
    assert run["positions"].shape == (s.steps + 1, 10, 2)
    assert np.array_equal(run["positions"][-1], m.positions)
    assert run["summary"] == s.fields and run["events"][0]["event"] == "start"
    assert run["steps"]["step"].tolist() == list(range(1, s.steps + 1))
    assert run["paths"]["robot"].dtype == np.int64
    with pytest.raises(ripsnav.InputError):
        ripsnav.certify(str(tmp_path / "missing"))


def test_render_frames(tmp_path):
    d = {"dim": 2, "map": {"builtin": "thesis-free"}, "robots": {"count": 6}, "max_steps": 3}
    s = ripsnav.Mission(ripsnav.Scenario.from_dict(d), out=str(tmp_path / "r")).run()
    lines = ripsnav.render(tmp_path / "r")
    frames = sorted(os.listdir(tmp_path / "r" / "frames"))
    assert frames == ["frame_%06d.png" % k for k in range(s.steps + 1)]
    assert len(lines) == 1 and lines[0].startswith("frames: ")
    lines = ripsnav.render(tmp_path / "r", out=tmp_path / "f2", every=2, size="320x180")
    assert sorted(os.listdir(tmp_path / "f2")) == ["frame_000000.png", "frame_000001.png"]
    assert "(2 frames, steps 0..2 every 2, 320x180" in lines[0]  # steps 0 and 2
    with pytest.raises(RuntimeError) as e:
        ripsnav.render(tmp_path / "r", size="huge")
    assert "--size" in str(e.value)


def test_render_failure_is_runtime_error(tmp_path):
    with pytest.raises(RuntimeError):
        ripsnav.render(tmp_path / "missing")


def test_shape_errors(square):
    before = np.zeros((2, 2))
    moves = {"robot": [0, 1], "from": [[0, 0]], "to": [[0, 0]], "t_start": [0], "t_end": [0]}
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.certify_step(square, before, moves, before, 10, 0.5)
    assert e.value.file == "moves" and "the same k" in e.value.message
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.certify_step(square, before, dict(moves, robot=[0]), np.zeros((3, 2)), 10, 0.5)
    assert str(e.value) == "after: expected as many robots as before"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.certify_step(square, np.zeros((2, 3)), moves, before, 10, 0.5)
    assert str(e.value) == "before: expected an array of shape (N, 2)"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.certify_step(square, before, dict(moves, robot=[0]), before, 0, 0.5)
    assert str(e.value) == "R: expected a finite number > 0"
    with pytest.raises(ripsnav.InputError) as e:
        square.clear([0, 0], [1, 1, 1], 0.5)
    assert str(e.value) == "b: expected 2 coordinates"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.complex([[0, 0]], 2.0, world=square)
    assert str(e.value) == "body_radius: world and body_radius go together"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.complex([[5, 5]], 2.0, world=square, body_radius=0.5)
    assert str(e.value) == "points: robot 0 is not in the free space of world"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.complex([[0, 0, 0]], 2.0, world=square, body_radius=0.5)
    assert str(e.value) == "world: is a 2D world, but points are 3D"


def test_load_world_options():
    f = data("movingai", "random-32-32-10.map")
    a = ripsnav.load_world(f)
    b = ripsnav.load_world(f, resolution=2, origin=[10, 20])
    assert a.bounds.tolist() == [[0, 0], [32, 32]] and b.bounds.tolist() == [[10, 20], [74, 84]]
    assert len(a.obstacles) == len(b.obstacles)
    # Every vertex maps by origin + resolution * (x, y).
    assert all(np.array_equal(q, [10, 20] + 2 * p) for p, q in zip(a.obstacles, b.obstacles))
    free = ripsnav.load_world("thesis-free")
    big = ripsnav.load_world("thesis-free", scale=2)
    assert np.array_equal(big.bounds, 2 * free.bounds)
    assert ("thesis-free", 2) in ripsnav.builtin_maps() and ("3d-window", 3) in ripsnav.builtin_maps()


@pytest.mark.parametrize("options, message", [
    ({"resolution": -1}, "load_world: map.resolution: expected a number > 0, got '-1'"),
    ({"scale": 2}, "load_world: map.scale: not an option of a movingai map (allowed: file format "
                   "resolution origin)"),
    ({"origin": [1, 2, 3]}, "load_world: map.origin: expected a list of 2 numbers, got a list of 3"),
])
def test_load_world_option_errors(options, message):
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.load_world(data("movingai", "random-32-32-10.map"), **options)
    assert str(e.value) == message
