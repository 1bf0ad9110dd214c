#!/usr/bin/env bash
# The build's unik_core include check (cmake/check_core_includes.cmake) must
# accept the real core and reject a core file that pulls in ROS, OpenCV or
# LCM, directly or through another header. Writes JUnit XML to $1.
set -uo pipefail
out="$1"
compiler="$2"
eigen="$3"
root="$(cd "$(dirname "$0")/../.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cases=()
failures=0

record() {  # classname, name, expect (0 accept / 1 reject), rc, log: one JUnit case
  local classname="$1" name="$2" expect="$3" rc="$4" log="$5" verdict=0
  [ "$rc" -eq 0 ] || verdict=1
  if [ "$verdict" -eq "$expect" ]; then
    cases+=("<testcase classname=\"$classname\" name=\"$name\"/>")
  else
    failures=$((failures + 1))
    local msg
    msg="$(printf '%s' "$log" | head -c 2000 | sed 's/&/\&amp;/g; s/</\&lt;/g; s/>/\&gt;/g')"
    cases+=("<testcase classname=\"$classname\" name=\"$name\"><failure message=\"expected $( [ "$expect" -eq 0 ] && echo accept || echo reject ), got rc=$rc\">$msg</failure></testcase>")
  fi
}

check() {  # name, source_dir, expect(0 ok / 1 reject)[, the one file to check]
  local name="$1" dir="$2" expect="$3" log rc
  local only=()
  [ $# -ge 4 ] && only=(-DFILES="$dir/$4")
  log="$(cmake -DCOMPILER="$compiler" -DSOURCE_DIR="$dir" -DEIGEN_INCLUDE="$eigen" \
    -DSTAMP="$work/stamp" "${only[@]}" -P "$root/cmake/check_core_includes.cmake" 2>&1)"
  rc=$?
  record CoreIncludeGuard "$name" "$expect" "$rc" "$log"
}

# A copy of the real core tree passes.
mkdir -p "$work/real/src"
cp -r "$root/src/core" "$work/real/src/"  # its headers too: src/core/include
check RealCoreIsAccepted "$work/real" 0

make_case() {  # name, include line, where (src|header)
  local dir="$work/$1"
  cp -r "$work/real" "$dir"
  if [ "$3" = header ]; then
    sed -i "0,/#include/s|#include|$2\n#include|" "$dir/src/core/include/unik_search/core/grid.hpp"
  else
    printf '%s\nint unused_symbol_for_check = 0;\n' "$2" > "$dir/src/core/bad.cpp"
  fi
  echo "$dir"
}
# Each rejection on the offending file alone (the whole tree takes ~9 s a
# pass), and through another header: a core source that includes grid.hpp.
check RosIncludeInSourceIsRejected "$(make_case ros '#include <ros/ros.h>' src)" 1 src/core/bad.cpp
check OpenCvIncludeInHeaderIsRejected "$(make_case cv '#include <opencv2/core.hpp>' header)" 1 \
  src/core/include/unik_search/core/grid.hpp
check OpenCvIncludeThroughAnotherHeaderIsRejected "$work/cv" 1 src/core/grid.cpp
check LcmIncludeIsRejected "$(make_case lcm '#include <lcm/lcm-cpp.hpp>' src)" 1 src/core/bad.cpp
check MessageHeaderIsRejected "$(make_case msg '#include <std_msgs/Header.h>' src)" 1 src/core/bad.cpp
# The same file clean is accepted alone too (the rejections are the include's doing).
check OneCleanFileIsAccepted "$work/real" 0 src/core/grid.cpp

# The layers above the core (cmake/check_layer_includes.cmake): the real
# lcm, perception and ros layers pass; a file of each that includes a layer
# it must not see is refused.
layer_check() {  # name, layer, source_dir, expect
  local name="$1" layer="$2" dir="$3" expect="$4" log rc
  log="$(cmake -DLAYER="$layer" -DSOURCE_DIR="$dir" -DSTAMP="$work/layer_stamp" \
    -P "$root/cmake/check_layer_includes.cmake" 2>&1)"
  rc=$?
  record LayerIncludeGuard "$name" "$expect" "$rc" "$log"
}
layer_check LcmLayerIsAccepted lcm "$root" 0
layer_check PerceptionLayerIsAccepted perception "$root" 0
mkdir -p "$work/layers/src/lcm" "$work/layers/src/perception"
printf '#include "unik_search/core/grid.hpp"\n#include <ros/ros.h>\n' > "$work/layers/src/lcm/bad.cpp"
layer_check LcmFileIncludingRosIsRejected lcm "$work/layers" 1
printf '#include <opencv2/core.hpp>\n#include "unik_search/lcm/auth.hpp"\n' > "$work/layers/src/perception/bad.cpp"
layer_check PerceptionFileIncludingLcmIsRejected perception "$work/layers" 1
layer_check RosLayerIsAccepted ros "$root" 0
mkdir -p "$work/layers/src/ros"
printf '#include <ros/ros.h>\n#include "unik_search/lcm/durable_log.hpp"\n' > "$work/layers/src/ros/bad.cpp"
layer_check RosFileIncludingLcmIsRejected ros "$work/layers" 1
mkdir -p "$work/cvros/src/ros/include/unik_search/ros"
printf '#include <opencv2/core.hpp>\n' > "$work/cvros/src/ros/include/unik_search/ros/bad.hpp"
layer_check RosHeaderIncludingOpenCvIsRejected ros "$work/cvros" 1
mkdir -p "$work/adapter/src/lcm"
printf '#include "unik_search/lcm/ros/bridge_params.hpp"\n' > "$work/adapter/src/lcm/bad.cpp"
layer_check LcmFileIncludingItsRosAdapterIsRejected lcm "$work/adapter" 1

mkdir -p "$(dirname "$out")"
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo "<testsuite name=\"CoreIncludeGuard\" tests=\"${#cases[@]}\" failures=\"$failures\">"
  printf '%s\n' "${cases[@]}"
  echo '</testsuite>'
} > "$out"
[ "$failures" -eq 0 ]
