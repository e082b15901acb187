#!/usr/bin/env bash
# Runs the pvpython that Scripts/install-paraview.sh unpacked into a private prefix.
#
#   SHAPESIM_PARAVIEW_PREFIX=DIR Scripts/pvpython.sh [pvpython arguments]
#
# DIR defaults to ${SHAPESIM_BUILD_DIR:-<source>/build}/paraview-prefix. The
# libraries and Python packages are not on the system paths (they are not
# installed as Debian packages), hence LD_LIBRARY_PATH and PYTHONPATH.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="${SHAPESIM_PARAVIEW_PREFIX:-${SHAPESIM_BUILD_DIR:-$here/build}/paraview-prefix}"
root="$prefix/root"
exe="$root/usr/bin/pvpython3.11"
if [ ! -x "$exe" ]; then
  echo "pvpython.sh: no ParaView in $prefix (run Scripts/install-paraview.sh $prefix)" >&2
  exit 1
fi

libdirs=()
for dir in "$root"/usr/lib/*/paraview-5.11; do
  # lib/<multiarch> holds the -pv5.11 libraries, lib/<multiarch>/paraview-5.11 the plugins.
  [ -d "$dir" ] && libdirs+=("$(dirname "$dir")" "$dir")
done
if ((${#libdirs[@]} == 0)); then
  echo "pvpython.sh: $root has no lib/<arch>/paraview-5.11 (broken unpack; rerun install-paraview.sh)" >&2
  exit 1
fi
ld_path="$(IFS=:; echo "${libdirs[*]}")"
export LD_LIBRARY_PATH="$ld_path${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# Ahead of the system's dist-packages: python3-vtk9's vtkmodules must not shadow ParaView's.
export PYTHONPATH="$root/usr/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}"
# pvpython embeds Debian's libpython3.11; a pyenv or venv Python must not leak in.
unset PYTHONHOME VIRTUAL_ENV
exec "$exe" "$@"
