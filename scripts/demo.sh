#!/usr/bin/env bash
# Sets up (installs missing Debian packages), builds, runs ripsnav's default mission (35 robots on
# the built-in thesis-dense map) and renders it: frames, plus demo.mp4 in the run folder when
# ffmpeg is installed. The frames sample the timed schedule (render --fps) so that the video shows
# the team moving at once, not one jump per step: FPS frames per schedule second (default 0.5,
# about 900 frames for the ~30 min schedule), played at VIDEO_FPS (default 20, i.e. 40x: a 45 s
# video). BUILD_DIR overrides the build folder (default: build). The last line printed is the run
# folder.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target ripsnav
# `run` prints the run folder last.
dir=$("$build"/bin/ripsnav run | tail -n 1)
video=()
command -v ffmpeg >/dev/null && video=(--video "$dir/demo.mp4" --video-fps "${VIDEO_FPS:-20}")
# Where the frames (and the video) are goes to stderr, so that stdout ends with the run folder.
"$build"/bin/ripsnav render "$dir" --fps "${FPS:-0.5}" "${video[@]}" >&2
echo "$dir"
