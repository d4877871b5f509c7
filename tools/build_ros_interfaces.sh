#!/usr/bin/env bash
# Build ros/nav2_msgs (Nav2 Jazzy's ComputePathToPose action) with the rosidl wheels of the
# venv into build/ros/install, for `igprm ros` to serve the action (`make ros` runs this).
# Usage: tools/build_ros_interfaces.sh [VENV]   (default .venv)
# Nothing outside the project is touched: the wheels' CMake exports name Python folders of
# the machine they were built on, which ros/nav2_msgs/CMakeLists.txt redirects to this Python.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=$(cd "${1:-.venv}" && pwd)
py="$venv/bin/python"
src=ros/nav2_msgs
out=build/ros
pyinc=$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
npinc=$("$py" -c 'import numpy; print(numpy.get_include())')
export AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv" PATH="$venv/bin:$PATH"
rm -rf "$out"
mkdir -p "$(dirname "$out")"
cmake -S "$src" -B "$out/build" -DCMAKE_INSTALL_PREFIX="$PWD/$out/install" -DBUILD_TESTING=OFF \
  '-DCMAKE_INSTALL_RPATH=$ORIGIN;$ORIGIN/../../..' \
  -DPython3_EXECUTABLE="$py" -DIGPRM_WHEEL_PYTHON_PREFIX=/opt/python/cp311-cp311 \
  -DIGPRM_PYTHON_INCLUDE="$pyinc" -DIGPRM_NUMPY_INCLUDE="$npinc" > "$out.log" 2>&1 \
  || { tail -30 "$out.log"; exit 1; }
cmake --build "$out/build" -j 2 >> "$out.log" 2>&1 || { tail -30 "$out.log"; exit 1; }
cmake --install "$out/build" >> "$out.log" 2>&1 || { tail -30 "$out.log"; exit 1; }
echo "built nav2_msgs (ComputePathToPose) into $out/install (log: $out.log)"
