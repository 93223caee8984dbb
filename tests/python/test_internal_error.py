"""A broken internal invariant (RIPSNAV_ASSERT) raises ripsnav.InternalError, a RuntimeError,
instead of aborting the interpreter, and a Mission that hit one refuses to go on. No public call
is known to reach an assert, so these use the module's private test hooks; without the opt-in at
import the hooks would abort this process and the tests would fail."""
import os

import pytest

import ripsnav
from ripsnav import _ripsnav

SMALL = {
    "dim": 2,
    "map": {"builtin": "thesis-free", "seed": 1},
    "robots": {"count": 12, "seed": 3},
    "max_steps": 30,
}
MODULE_CPP = os.path.join("python", "module.cpp")
MISSION_CPP = os.path.join("python", "bind_mission.cpp")


def test_internal_error_is_a_runtime_error_with_the_assert_line():
    assert issubclass(ripsnav.InternalError, RuntimeError)
    assert not issubclass(ripsnav.InternalError, ValueError)
    with pytest.raises(ripsnav.InternalError) as e:
        _ripsnav._internal_error_for_tests()
    msg = str(e.value)
    assert msg.startswith("internal error at ") and msg.endswith(": test hook (false)")
    where = msg[len("internal error at "):-len(": test hook (false)")]
    path, line = where.rsplit(":", 1)
    assert path.endswith(MODULE_CPP) and int(line) > 0
    # The interpreter goes on, and so does the library.
    assert ripsnav.Scenario.from_dict(SMALL).resolved()["robots"]["count"] == 12


def test_a_runtime_error_handler_catches_it():
    with pytest.raises(RuntimeError, match=r"^internal error at .*: test hook \(false\)$"):
        _ripsnav._internal_error_for_tests()


def test_mission_refuses_to_go_on_after_an_internal_error(tmp_path):
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL), out=str(tmp_path / "r"))
    first = m.step()
    assert first.recorded and m.step_count == 1
    with pytest.raises(ripsnav.InternalError, match=r": mission test hook \(false\)$") as e:
        m._m._internal_error_for_tests()
    assert MISSION_CPP in str(e.value)
    for call in (m.step, m.run, m.finish, m._m._step_native):
        with pytest.raises(RuntimeError, match=r"^this Mission is unusable after an internal "
                                               r"error \(internal error at .*\); start a new one$"):
            call()
    assert m.step_count == 1
    # A broken session is not finished: its run folder has no summary.json.
    assert not (tmp_path / "r" / "summary.json").exists()
    # A new mission runs as usual.
    assert ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL)).run(max_steps=2).steps == 2


def test_internal_error_inside_run_is_not_taken_for_an_interrupt(tmp_path):
    m = ripsnav.Mission(ripsnav.Scenario.from_dict(SMALL), out=str(tmp_path / "r"))

    def cb(r):
        m._m._internal_error_for_tests()  # as a step that breaks an invariant would

    with pytest.raises(ripsnav.InternalError):
        m.run(callback=cb)
    assert m.status == "running" and m.step_count == 1
    assert not (tmp_path / "r" / "summary.json").exists()
    with pytest.raises(RuntimeError, match="unusable"):
        m.run()
