#!/usr/bin/env bash
# Sets up (installs missing Debian packages), builds, runs ripsnav's default mission (35 robots on
# the built-in thesis-dense map) and renders it: frames, plus demo.mp4 when ffmpeg is installed.
# BUILD_DIR overrides the build folder (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target ripsnav
video=()
command -v ffmpeg >/dev/null && video=(--video demo.mp4)
"$build"/bin/ripsnav run --render "${video[@]}"
