"""Shared fixtures of the Python tests (ctest runs them with PYTHONPATH=<build>/python and
RIPSNAV_BINARY=<build>/bin/ripsnav)."""
import os
import subprocess

import pytest

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def binary():
    exe = os.environ.get("RIPSNAV_BINARY")
    if not exe:
        import ripsnav
        exe = os.path.join(ripsnav._ripsnav._binary_dir, "ripsnav")
    assert os.path.exists(exe), exe
    return exe


@pytest.fixture(scope="session")
def cli(binary):
    """Runs ripsnav with args; returns (exit code, stdout, stderr)."""
    def run(*args):
        p = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr
    return run


def data(*parts):
    return os.path.join(SOURCE_DIR, "tests", "data", *parts)


def preset(name):
    return os.path.join(SOURCE_DIR, "maps", "presets", name)


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()
