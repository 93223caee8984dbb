"""The package itself: import, install, docstrings, the example sweep."""
import csv
import os
import subprocess
import sys

import ripsnav
from conftest import SOURCE_DIR

BUILD = os.environ.get("RIPSNAV_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))


def test_import_from_the_build(cli):
    assert os.path.dirname(ripsnav.__file__) == os.path.join(BUILD, "python", "ripsnav")
    code, out, _ = cli("--version")
    assert code == 0 and ripsnav.__version__ in out
    assert issubclass(ripsnav.InputError, ValueError)


def test_everything_has_a_docstring():
    for name in ripsnav.__all__:
        obj = getattr(ripsnav, name)
        if name == "__version__":
            continue
        assert obj.__doc__, name
    for cls in (ripsnav.Mission, ripsnav.World, ripsnav.StepResult, ripsnav.Scenario):
        for attr, v in vars(cls).items():
            if not attr.startswith("_") and (callable(v) or isinstance(v, property)):
                assert getattr(cls, attr).__doc__, cls.__name__ + "." + attr


def test_install_component(tmp_path):
    cmake = os.environ.get("RIPSNAV_CMAKE", "cmake")
    p = subprocess.run([cmake, "--install", BUILD, "--component", "python", "--prefix", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    site = tmp_path / "lib" / ("python%d.%d" % sys.version_info[:2]) / "dist-packages"
    names = sorted(os.listdir(site / "ripsnav"))
    assert "__init__.py" in names and any(n.startswith("_ripsnav.") and n.endswith(".so") for n in names)
    env = dict(os.environ, PYTHONPATH=str(site))
    q = subprocess.run([sys.executable, "-c", "import ripsnav; print(ripsnav.__file__); "
                        "print(ripsnav.Scenario.default().name)"], capture_output=True, text=True, env=env)
    assert q.returncode == 0, q.stderr
    assert q.stdout.splitlines() == [str(site / "ripsnav" / "__init__.py"), "thesis-dense"]


def test_example_sweep(tmp_path):
    script = os.path.join(SOURCE_DIR, "examples", "python", "sweep.py")
    p = subprocess.run([sys.executable, script, "--robots", "5,8", "--maps", "thesis-free",
                        "--max-steps", "10", "--out", str(tmp_path), "--no-plot"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(open(tmp_path / "sweep.csv")))
    assert [(r["map"], r["robots"]) for r in rows] == [("thesis-free", "5"), ("thesis-free", "8")]
    assert all(r["violations"] == "0" for r in rows)
    # The same missions run directly give the same figures (deterministic).
    s = ripsnav.Scenario.from_dict({"dim": 2, "map": {"builtin": "thesis-free", "seed": 1},
                                    "robots": {"count": 8, "seed": 1}, "max_steps": 10})
    assert int(rows[1]["steps"]) == ripsnav.Mission(s).run().steps
