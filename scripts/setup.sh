#!/usr/bin/env bash
# Installs ripsnav's Debian 12 build and test dependencies, only what is missing.
# Idempotent; runs as root, or through sudo otherwise.
#   scripts/setup.sh            required packages
#   scripts/setup.sh --extras   also the optional ffmpeg and python3-matplotlib
set -euo pipefail

required=(
  build-essential cmake ninja-build ccache pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev libeigen3-dev
  libembree-dev libosmesa6-dev libpng-dev zlib1g-dev libfreetype-dev fonts-dejavu-core
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev liboctomap-dev
  cyclonedds-dev cyclonedds-tools
  python3-dev pybind11-dev python3-numpy python3-pytest
)
extras=(ffmpeg python3-matplotlib python3-yaml)

want=("${required[@]}")
[[ ${1:-} == --extras ]] && want+=("${extras[@]}")

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#want[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
