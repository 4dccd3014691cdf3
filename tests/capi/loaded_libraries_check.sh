#!/usr/bin/env bash
# The C library fuses clouds and reads fuse logs, so it loads the core's dependencies and the log
# formats' (TBB, zstd, xxhash, simdjson) and none of the sensor side's: no PCL, VTK, Embree, OctoMap,
# Assimp, urdfdom, yaml-cpp or ROS (issue 24). ldd lists everything the loader maps for it, transitively.
#   loaded_libraries_check.sh LIBRARY
set -euo pipefail
lib=$1
[ -f "$lib" ] || { echo "$lib: no such library"; exit 1; }
loaded=$(ldd "$lib" | awk '{print $1}')
[ -n "$loaded" ] || { echo "$lib: ldd lists nothing"; exit 1; }
printf '%s\n' "$loaded" | grep -q '^libtbb' || { echo "$lib does not load TBB: is this the C library?"; exit 1; }
heavy=$(printf '%s\n' "$loaded" | grep -E '^lib(pcl|vtk|embree|octo|assimp|urdf|yaml-cpp|ros|boost|console_bridge|flann|qhull|mpi)' || true)
if [ -n "$heavy" ]; then
  echo "$lib loads libraries that fusion does not use:"
  printf '%s\n' "$heavy"
  exit 1
fi
echo "$lib loads $(printf '%s\n' "$loaded" | wc -l) libraries, none of PCL, VTK, Embree, OctoMap, Assimp, urdfdom, yaml-cpp or ROS"
