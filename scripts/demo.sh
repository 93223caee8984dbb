#!/usr/bin/env bash
# Sets up (installs missing Debian packages), builds, and runs ripsnav's main job on a built-in
# default. BUILD_DIR overrides the build folder (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target ripsnav
"$build"/bin/ripsnav complex --points examples/band.csv --radius 10 --delta 0.5 --goal 150,250
