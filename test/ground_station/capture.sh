#!/usr/bin/env bash
# Run by test_ground_station.py as scripts/field_test's extra namespace
# (--adversary): the ground station as a person at a laptop would run it.
# capture.sh OUT TEAM_KEY MISSION TEAM_SIZE GRID WAIT_S OBSERVER_KEY
# (OBSERVER_KEY: the station's key, listed in the field test's roster; the
# bridge writes its counts to OUT/bridge.json when it stops)
# Starts its own ROS master, ground_station.launch (RViz on an Xvfb screen
# of 1400x900) and unik_status in a tmux pane; once the board shows the
# event the test waits for (the last robot STALE, every other one ok: the
# field test kills it) it waits 3 s (RViz redraws at 1 Hz, the stale grey
# included) and writes OUT/screenshot.png (import -window root) and
# OUT/board.txt (tmux capture-pane), then stops everything it started. After
# WAIT_S without the event it captures anyway and says so (the test then
# fails on what the board shows).
set -u
out="$1" key="$2" mission="$3" team_size="$4" grid="$5" wait_s="$6" observer_key="$7"
root="$(cd "$(dirname "$0")/../.." && pwd)"
mkdir -p "$out"
# shellcheck disable=SC1091
source "$root/scripts/common.sh"
unik_env
export ROS_MASTER_URI=http://127.0.0.1:11390 ROS_IP=127.0.0.1 ROS_HOME="$out/ros_home"
export ROSCONSOLE_STDOUT_LINE_BUFFERED=1
unset ROS_HOSTNAME

if [ "${8:-}" = "--inner" ]; then  # on the Xvfb display (xvfb-run runs sh: no exported functions)
  roslaunch -p 11390 --screen unik_search ground_station.launch team_size:="$team_size" team_key:="$key" \
    mission:="$mission" grid:="$grid" peer_stale_after:=3 observer_key:="$observer_key" \
    bridge_stats:="$out/bridge.json" > "$out/launch.txt" 2>&1 &
  launch=$!
  sock="$out/tmux.sock"
  tmux -S "$sock" new-session -d -x 110 -y 24 "$root/scripts/run unik_status; sleep 60"
  last=$((team_size - 1))
  waited=0
  until tmux -S "$sock" capture-pane -p -t 0 > "$out/board_poll.txt" 2>/dev/null &&
        grep -Eq "^$last .*STALE\$" "$out/board_poll.txt" &&
        [ "$(grep -Ec '^[0-9]+ .* ok$' "$out/board_poll.txt")" -eq "$last" ]; do
    if [ "$waited" -ge "$wait_s" ]; then
      echo "capture.sh: after $wait_s s the board does not show robot $last STALE and the others ok; capturing anyway"
      break
    fi
    sleep 1
    waited=$((waited + 1))
  done
  echo "capture.sh: the board showed the event after about $waited s"
  sleep 3
  import -window root "$out/screenshot.png"
  tmux -S "$sock" capture-pane -p -t 0 > "$out/board.txt"
  tmux -S "$sock" kill-server
  kill -INT "$launch"
  wait "$launch"
  exit 0
fi
xvfb-run -a -s "-screen 0 1400x900x24" "$0" "$@" --inner
echo "capture.sh: done"
