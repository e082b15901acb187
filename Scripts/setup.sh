#!/usr/bin/env bash
# ShapeSim set-up on Debian 12: installs what is missing, configures, builds,
# then runs the demo or the tests.
#
#   Scripts/setup.sh demo   # install + build + run the main job on generated data
#   Scripts/setup.sh test   # install + build + run the test suite (what CI runs)
#   Scripts/setup.sh build  # install + build only
#
# Idempotent and non-interactive; needs root (or sudo) only when packages are missing.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SHAPESIM_BUILD_DIR:-$here/build}"
action="${1:-build}"

packages=(
  build-essential cmake ninja-build pkg-config
  # libosmesa6-dev: the OSMesa window, optional (-DSHAPESIM_ENABLE_OSMESA=OFF builds EGL only,
  # e.g. on Mesa 25.1+, which removed OSMesa; see Documentation/rendering.md)
  libvtk9-dev libosmesa6-dev libegl-dev libegl1-mesa-dev libgl1-mesa-dri
  # the Python package shapesim: VTK's wrapper tools (vtkWrapPython-9.1) and vtkmodules
  # (also a dependency of libvtk9-dev), numpy for the Python tests
  python3-vtk9 python3-numpy
  libeigen3-dev libopenmesh-dev libsqlite3-dev
  # zstd: the index's coding of the descriptors' exterior codes
  libzstd-dev
  # FAISS: the embedding index of the search pre-filter, optional (SHAPESIM_ENABLE_FAISS)
  libfaiss-dev
  # CGAL (header-only): the validator's faired hole fills (Polygon Mesh Processing)
  libcgal-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev
  openmpi-bin libopenmpi-dev
  clang-14 libclang-rt-14-dev libfuzzer-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

jobs="$(nproc 2>/dev/null || echo 2)"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
fi
cmake --build "$build" --parallel "$jobs" >&2

case "$action" in
  build) ;;
  demo)
    exec "$here/Scripts/demo.sh" "$build/bin/shapesim"
    ;;
  test)
    # pvpython for the ParaView tests, unpacked beside libvtk9-dev (see the script);
    # the tests read it from this prefix (CMake's SHAPESIM_PARAVIEW_PREFIX default).
    "$here/Scripts/install-paraview.sh" "$build/paraview-prefix"
    cd "$build"
    exec ctest --output-on-failure --parallel "$jobs" --timeout 1200
    ;;
  *)
    echo "setup: unknown action '$action' (demo, test or build)" >&2
    exit 2
    ;;
esac
