#!/usr/bin/env bash
# Install the Debian bookworm packages strapcal needs to build and test. Idempotent and quiet
# when everything is present. Usage: scripts/deps.sh [build|test]   (test adds the test tools)
set -euo pipefail
mode=${1:-build}
pkgs=(cmake ninja-build g++ pkg-config libeigen3-dev libnlopt-cxx-dev libgpiod-dev libgtest-dev
      libgmock-dev nlohmann-json3-dev libcli11-dev libssl-dev gnuplot-nox python3 python3-venv)
pkgs+=(libsqlite3-dev libzstd-dev liblz4-dev libbz2-dev)  # ROS bag readers (host/src/importers/ros_*)
if [ "$mode" = test ]; then
  pkgs+=(clang clang-tidy clang-format cppcheck libclang-rt-14-dev gcc-arm-none-eabi
         libnewlib-arm-none-eabi qemu-system-arm can-utils i2c-tools)
fi
# The calibration database (host/src/db): SQLite and libpq to build, the server for its tests.
pkgs+=(libpq-dev)  # libsqlite3-dev: above
if [ "$mode" = test ]; then pkgs+=(postgresql); fi
if [ "$mode" = test ]; then pkgs+=(tmux); fi  # tests/guide: record --guide in a terminal
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" = 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
