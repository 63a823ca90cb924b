#!/usr/bin/env bash
# Installs the Debian packages a role needs. Usage: scripts/setup.sh [server|viewer|test]...
#   server  what sph-server, sphctl and the tools need (no display libraries)
#   viewer  plus SDL2, OpenGL and Dear ImGui for sph-viewer
#   test    plus GoogleTest, Google Benchmark, Xvfb, gnuplot and clang (fuzzing) for the test suite
set -euo pipefail

server_pkgs=(build-essential cmake pkg-config git ca-certificates
  libeigen3-dev libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler libcli11-dev
  libzstd-dev)
viewer_pkgs=(libsdl2-dev libimgui-dev libstb-dev libgl-dev libegl-dev libgl1-mesa-dri)
test_pkgs=(libgtest-dev libgmock-dev libbenchmark-dev xvfb xauth gnuplot-nox clang libclang-rt-14-dev)

pkgs=("${server_pkgs[@]}")
for role in "${@:-server}"; do
  case "$role" in
    server) ;;
    viewer) pkgs+=("${viewer_pkgs[@]}") ;;
    test) pkgs+=("${viewer_pkgs[@]}" "${test_pkgs[@]}") ;;
    *) echo "setup.sh: unknown role '$role' (use server, viewer or test)" >&2; exit 2 ;;
  esac
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
echo "== installing ${#pkgs[@]} packages"
$SUDO apt-get update -q
$SUDO apt-get install -y -q "${pkgs[@]}"
