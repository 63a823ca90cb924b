#!/usr/bin/env bash
# The main job: installs what it needs, builds (Release) and starts sph-server on its built-in
# default scene (a dam break), plus sph-viewer when a display is available. Ctrl-C stops both.
# Extra arguments go to sph-server (see build/server/sph-server --help).
set -euo pipefail
cd "$(dirname "$0")/.."

have_display=0
if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then have_display=1; fi

if [ "${SPH_SKIP_INSTALL:-0}" != 1 ]; then
  if [ "$have_display" = 1 ]; then bash scripts/setup.sh viewer; else bash scripts/setup.sh server; fi
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSPH_BUILD_TESTS=OFF
cmake --build build -j"$(nproc)"

# Idle OpenMP threads sleep instead of spinning: the server shares its cores with the network
# thread, the mesh and (on a laptop) the viewer (figures: docs/design.md, "Threads").
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
server=build/server/sph-server
viewer=build/viewer/sph-viewer
"$server" "$@" &
server_pid=$!
trap 'kill $server_pid 2>/dev/null; wait $server_pid 2>/dev/null' EXIT INT TERM
if [ "$have_display" = 1 ] && [ -x "$viewer" ]; then
  "$viewer"   # connects to the server's default loopback endpoints
  kill "$server_pid" 2>/dev/null || true
else
  echo "No display (or no viewer built): the server runs headless; watch it with"
  echo "  build/tools/sphctl/sphctl watch"
  wait "$server_pid"
fi
