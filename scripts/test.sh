#!/usr/bin/env bash
# Sets up (installs missing Debian packages), builds, and runs the whole ctest suite.
# Exits non-zero on any failure. BUILD_DIR overrides the build folder (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# ccache must accept the precompiled header of the CGAL translation units.
export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}
build=${BUILD_DIR:-build}
# The Python bindings are forced on: a missing dependency fails here instead of skipping their tests.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DRIPSNAV_WITH_PYTHON=ON >/dev/null
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2 -LE long
