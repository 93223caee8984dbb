"""Mission: the CLI's run folder byte for byte, step(), run(), positions, callbacks, Ctrl-C,
modes, determinism."""
import json
import os
import signal
import threading

import numpy as np
import pytest

import ripsnav
from conftest import data, read_bytes

SMALL = {
    "dim": 2,
    "map": {"builtin": "thesis-free", "seed": 1},
    "robots": {"count": 12, "seed": 3},
    "max_steps": 30,
}
# Files of a run folder that hold no wall-clock figure (steps.csv has compute_ms, summary.json
# compute totals and the version).
EXACT_FILES = ("trajectory.csv", "paths.csv", "pushes.csv", "events.jsonl", "world.json")
TIMED_KEYS = {"compute_ms_total", "compute_ms_per_step", "certify_ms_total", "version"}


def write_scenario(tmp_path, d, name="small"):
    import ripsnav._scenario as sc
    f = tmp_path / (name + ".yaml")
    f.write_text(sc._yaml(d) + "\n")
    return str(f)


def steps_without_timings(path):
    rows = [line.split(",") for line in open(path).read().splitlines()]
    drop = {rows[0].index(c) for c in ("compute_ms", "certify_ms")}
    return [[v for k, v in enumerate(r) if k not in drop] for r in rows]


def compare_with_cli(cli, scenario_file, tmp_path, mode=None, extra=(), **mission_options):
    cdir, pdir = tmp_path / "cli", tmp_path / "py"
    args = ["run", scenario_file, "--out", cdir, "--quiet", *extra]
    if mode:
        args += ["--mode", mode]
    code, out, err = cli(*args)
    assert code == 0, err
    m = ripsnav.Mission(ripsnav.Scenario.from_file(scenario_file), mode=mode, out=str(pdir),
                        **mission_options)
    summary = m.run()
    for f in EXACT_FILES:
        assert read_bytes(pdir / f) == read_bytes(cdir / f), f
    assert steps_without_timings(pdir / "steps.csv") == steps_without_timings(cdir / "steps.csv")
    cs = json.load(open(cdir / "summary.json"))
    ps = json.load(open(pdir / "summary.json"))
    assert {k: v for k, v in ps.items() if k not in TIMED_KEYS} == \
           {k: v for k, v in cs.items() if k not in TIMED_KEYS}
    assert summary.fields == ps
    # Under its version line (test_package checks the versions agree).
    resolved = [read_bytes(d / "scenario.resolved.yaml").split(b"\n", 1) for d in (pdir, cdir)]
    assert resolved[0][1] == resolved[1][1] and resolved[0][0].startswith(b"# ripsnav ")
    return m, summary, cs


def test_centralized_equals_cli(cli, tmp_path):
    m, summary, cs = compare_with_cli(cli, write_scenario(tmp_path, SMALL), tmp_path)
    assert summary.status == cs["status"] and summary.steps == cs["steps"] == m.step_count
    run = ripsnav.read_run(tmp_path / "cli")
    assert np.array_equal(m.positions, run["positions"][-1])
    assert m.done and m.status == cs["status"]


def test_decentralized_equals_cli(cli, tmp_path):
    d = dict(SMALL, max_steps=12)
    m, summary, cs = compare_with_cli(cli, write_scenario(tmp_path, d), tmp_path, mode="decentralized")
    assert cs["mode"] == "decentralized" and summary.messages_total == cs["messages_total"] > 0


def test_3d_mission_equals_cli(cli, tmp_path):
    d = {"dim": 3, "map": {"builtin": "3d-window", "seed": 1}, "radius": 10, "delta": 1.5,
         "robots": {"count": 8, "radius": 1.0, "start": [0, 0, 0], "seed": 1},
         "goal": {"position": [60, 60, 60]}, "max_steps": 15}
    m, summary, _ = compare_with_cli(cli, write_scenario(tmp_path, d, "w3"), tmp_path)
    assert m.positions.shape == (8, 3) and m.dim == 3


def test_step_by_step_follows_the_trajectory(cli, tmp_path):
    f = write_scenario(tmp_path, SMALL)
    code, _, err = cli("run", f, "--out", tmp_path / "cli", "--quiet")
    assert code == 0, err
    run = ripsnav.read_run(tmp_path / "cli")
    m = ripsnav.Mission(ripsnav.Scenario.from_file(f))
    assert m.status == "running" and m.step_count == 0
    assert np.array_equal(m.positions, run["positions"][0])
    k = 0
    while not m.done:
        before = m.positions
        r = m.step()
        if not r.recorded:
            break
        k += 1
        assert r.step == k == m.step_count
        after = m.positions
        assert np.array_equal(after, run["positions"][k])
        # The moves lead from before to after; robots without one stand still.
        assert r.move_from.shape == r.move_to.shape == (len(r.move_robot), 2)
        assert np.array_equal(before[r.move_robot], r.move_from)
        assert np.array_equal(after[r.move_robot], r.move_to)
        still = np.setdiff1d(np.arange(m.robots), r.move_robot)
        assert np.array_equal(before[still], after[still])
        assert np.all(r.t_start <= r.t_end) and r.t_start.shape == r.t_end.shape == r.move_push.shape
        assert r.status in ("moved", "fixed-point", "cancelled")
        assert len(r.pushes) == r.metrics["pushes"]
        if r.status == "moved":
            assert r.pushes[0]["path"] == r.path and r.path[0] == r.tail
            assert r.frontier.shape == (2,)
    assert k == run["summary"]["steps"]
    assert m.finish().status == run["summary"]["status"]


def test_arrays_are_read_only_float64():
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL))
    p = m.positions
    assert p.dtype == np.float64 and p.shape == (12, 2) and not p.flags.writeable
    with pytest.raises(ValueError):
        p[0, 0] = 1.0
    r = m.step()
    for a in (r.move_from, r.move_to, r.t_start, r.move_robot, r.frontier):
        assert not a.flags.writeable
    assert r.move_robot.dtype == np.int64
    assert m.active.dtype == np.bool_ and m.active.all()
    assert m.goal.shape == (2,) and m.dir is None


def test_determinism():
    a = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL))
    b = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL))
    sa, sb = a.run(), b.run()
    assert np.array_equal(a.positions, b.positions)
    ka = {k: v for k, v in sa.fields.items() if k not in TIMED_KEYS}
    kb = {k: v for k, v in sb.fields.items() if k not in TIMED_KEYS}
    assert ka == kb


def test_run_max_steps_and_callback_stop(tmp_path):
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL), out=str(tmp_path / "r"))
    seen = []

    def cb(r):
        seen.append(r.step)
        return len(seen) < 3

    s = m.run(callback=cb)
    assert seen == [1, 2, 3] and s.status == "interrupted" and s.steps == 3
    assert json.load(open(tmp_path / "r" / "summary.json"))["status"] == "interrupted"
    assert ripsnav.certify(str(tmp_path / "r"))["ok"]


def test_run_max_steps():
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL))
    s = m.run(max_steps=2)
    assert s.steps == 2 == m.step_count


def test_ctrl_c_ends_interrupted(tmp_path):
    d = dict(SMALL, max_steps=100000, robots={"count": 12, "seed": 3})
    d["goal"] = {"position": [150, 250], "radius": 1}  # never gathered within the test
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(d), out=str(tmp_path / "r"))

    def cb(r):
        if r.step == 2:  # SIGINT from another thread: it arrives while C++ plans
            threading.Thread(target=os.kill, args=(os.getpid(), signal.SIGINT)).start()

    with pytest.raises(KeyboardInterrupt):
        m.run(callback=cb)
    assert m.status == "interrupted" and m.step_count >= 2
    assert json.load(open(tmp_path / "r" / "summary.json"))["status"] == "interrupted"
    assert ripsnav.certify(str(tmp_path / "r"))["ok"]


def test_callback_exception_propagates_and_ends_the_mission(tmp_path):
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL), out=str(tmp_path / "r"))

    def cb(r):
        raise ZeroDivisionError("mine")

    with pytest.raises(ZeroDivisionError):
        m.run(callback=cb)
    assert m.status == "interrupted" and m.step_count == 1
    assert json.load(open(tmp_path / "r" / "summary.json"))["steps"] == 1


def test_mode_dds_is_refused():
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL), mode="dds")
    assert str(e.value) == ("mode: mode dds is not supported from Python: its agents are separate "
                            "processes; run `ripsnav run --mode dds` and read the run folder with "
                            "ripsnav.read_run()")


def test_bad_options():
    s = ripsnav.Scenario.from_dict(SMALL)
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Mission(s, mode="central")
    assert str(e.value) == "mode: expected centralized or decentralized, got 'central'"
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Mission(s, mode="decentralized", consensus="gossip")
    assert e.value.file == "--consensus"
    naive = ripsnav.Scenario.from_dict(dict(SMALL, planner={"tail": "naive"}))
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Mission(naive, mode="decentralized")
    assert str(e.value) == ("<dict>: tail: naive (the Fig. 4.4 counterexample) exists only in "
                            "mode: centralized")


def test_scenario_error_found_on_the_world_names_the_key():
    d = dict(SMALL, goal={"position": [-1000, -1000]})
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Mission(ripsnav.Scenario.from_dict(d))
    assert e.value.file == "<dict>" and e.value.line == 0
    assert e.value.message.startswith("goal.position: (-1000, -1000)")


def test_events_fail_and_trajectory_every(cli, tmp_path):
    d = dict(SMALL, events=[{"fail": {"step": 3, "robots": [5]}}])
    m, summary, _ = compare_with_cli(cli, write_scenario(tmp_path, d), tmp_path,
                                     extra=("--trajectory-every", "4"), trajectory_every=4)
    assert not m.active[5] and m.active.sum() == 11


def test_trajectory_every_must_be_non_negative():
    with pytest.raises(ripsnav.InputError) as e:
        ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL), trajectory_every=-1)
    assert str(e.value) == "trajectory_every: expected an integer >= 0"


def test_warnings_are_python_warnings():
    d = dict(SMALL, planner={"pushes": 5})
    with pytest.warns(RuntimeWarning) as w:
        m = ripsnav.Mission(ripsnav.Scenario.from_dict(d), mode="decentralized")
    expected = "planner.pushes: 5 resolved to 1 (the decentralized runtime plans at most 1 per step)"
    assert [str(x.message) for x in w] == [expected] and m.warnings == [expected]


def _sparse(seed):
    return ripsnav.Scenario.from_dict({"dim": 2, "map": {"builtin": "thesis-sparse", "seed": 1},
                                       "robots": {"count": 30, "seed": seed}, "max_steps": 40})


def test_missions_in_threads_equal_sequential_ones():
    # Planning releases the GIL: missions in threads run at once and give the same results.
    seq = {}
    for sd in (1, 2, 3):
        m = ripsnav.Mission(_sparse(sd))
        m.run()
        seq[sd] = m.positions
    par = {}

    def work(sd):
        m = ripsnav.Mission(_sparse(sd))
        m.run()
        par[sd] = m.positions

    ts = [threading.Thread(target=work, args=(sd,)) for sd in (1, 2, 3)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert all(np.array_equal(seq[k], par[k]) for k in seq)


def test_one_openmp_thread_gives_the_same_mission():
    import subprocess
    import sys
    code = ("import ripsnav, sys; s = ripsnav.Scenario.from_dict({'dim': 2, 'map': {'builtin': "
            "'thesis-sparse', 'seed': 1}, 'robots': {'count': 30, 'seed': 2}, 'max_steps': 40}); "
            "m = ripsnav.Mission(s); m.run(); sys.stdout.buffer.write(m.positions.tobytes())")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert p.returncode == 0, p.stderr
    m = ripsnav.Mission(_sparse(2))
    m.run()
    assert p.stdout == m.positions.tobytes()
