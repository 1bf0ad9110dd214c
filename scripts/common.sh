# Shared by the scripts/ commands: paths and environment. Source, don't run.
UNIK_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
UNIK_BUILD="${UNIK_BUILD:-$UNIK_ROOT/build}"
UNIK_DEPS="$UNIK_ROOT/.deps"
# catkin needs Debian's interpreter (the first python3 on PATH may lack catkin_pkg).
UNIK_PYTHON=/usr/bin/python3

unik_log() { printf '[unik] %s\n' "$*" >&2; }
unik_die() { printf '[unik] error: %s\n' "$*" >&2; exit 1; }

# Sets up the environment of the built package (devel space, ROS paths, the
# project-local LCM). Safe to call more than once.
unik_env() {
  [ -f "$UNIK_BUILD/devel/setup.bash" ] || unik_die "no build in $UNIK_BUILD: run scripts/build"
  # setup.bash reads unset variables.
  set +u
  # shellcheck disable=SC1091
  source "$UNIK_BUILD/devel/setup.bash"
  set -u
  # This checkout's package first; a build shared with another checkout (a
  # git worktree using UNIK_BUILD) lists that checkout's copy too, which
  # roslaunch would refuse as a second unik_search: left out.
  local entry package_path="$UNIK_ROOT"
  local IFS=:
  for entry in ${ROS_PACKAGE_PATH:-}; do
    [ "$entry" != "$UNIK_ROOT" ] || continue
    grep -qs "<name>unik_search</name>" "$entry/package.xml" && continue
    package_path+=":$entry"
  done
  unset IFS
  export ROS_PACKAGE_PATH="$package_path"
  if [ -d "$UNIK_DEPS/lcm/bin" ]; then
    export PATH="$UNIK_DEPS/lcm/bin:$PATH"
    export LD_LIBRARY_PATH="$UNIK_DEPS/lcm/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  fi
  # Upstream's lcm module and the build's lcm-gen --python types (unik_lcm).
  local python_path="$UNIK_BUILD/lcmtypes/python"
  [ -d "$UNIK_DEPS/lcm/python" ] && python_path="$UNIK_DEPS/lcm/python:$python_path"
  export PYTHONPATH="$python_path${PYTHONPATH:+:$PYTHONPATH}"
  export UNIK_MODELS="${UNIK_MODELS:-$UNIK_DEPS/models}"
  export PYTHONUNBUFFERED=1
}
