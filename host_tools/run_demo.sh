#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The README's run command: sets up, builds the release preset, starts tachyd
# on the simulated instrument (built-in `lab` scene, `ms60-like` profile) and
# runs a scripted tachyctl session against it, then stops the daemon.
#
#   host_tools/run_demo.sh            the scripted session
#   host_tools/run_demo.sh --serve    just start tachyd in the foreground (Ctrl-C stops it)
#
# TACHY_PORT (default 7870) picks the port; the journal goes to a temporary
# directory that is removed afterwards (printed, so it can be kept with
# TACHY_KEEP_JOURNAL=1).
set -euo pipefail
cd "$(dirname "$0")/.."
host_tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target tachyd tachyctl >/dev/null

bin=build/release/bin
port=${TACHY_PORT:-7870}
if [[ "${1:-}" == "--serve" ]]; then
  exec "$bin/tachyd" --listen "127.0.0.1:$port"
fi

journal=$(mktemp -d /tmp/tachy-demo-journal.XXXXXX)
"$bin/tachyd" --listen "127.0.0.1:$port" --journal "$journal" --station-name demo 2>"$journal/tachyd.log" &
daemon=$!
cleanup() {
  kill "$daemon" 2>/dev/null || true
  wait "$daemon" 2>/dev/null || true
  if [[ "${TACHY_KEEP_JOURNAL:-0}" != 1 ]]; then rm -rf "$journal"; fi
}
trap cleanup EXIT

ctl() { "$bin/tachyctl" --connect "127.0.0.1:$port" "$@"; }
for _ in $(seq 50); do ctl ping >/dev/null 2>&1 && break; sleep 0.1; done
ctl ping >/dev/null || { echo "tachyd did not start:"; cat "$journal/tachyd.log"; exit 1; }

step() { printf '\n== %s\n$ tachyctl %s\n' "$1" "${*:2}"; ctl "${@:2}"; }

step "The instrument" info
step "Aim at the centre of the corner target (the lab station looks at it at Hz 0)" move 0 90
step "One reflectorless shot (journalled before it is reported)" measure
step "Circular scan (thesis eqn. 6.2) around the target's top-right corner: the shots that straddle the edge show the mixed distances of fig. 5.1" \
  scan circle --center-hz 3.58 --center-v 87.32 --radius 1.5 --points 24
step "Sample directions measured in slew-time (TSP) order" \
  scan points --tsp --targets '[[-40,95],[35,80],[-20,70],[10,100],[40,92],[-35,75],[0,88],[25,70]]'
step "Controller state" status
printf '\n== The journal as CSV (first lines)\n$ tachyctl journal export --format csv | head -5\n'
ctl journal export --format csv | head -5
printf '\nThe same over plain netcat:\n$ printf %%s\\\\n %s | nc -q1 127.0.0.1 %s\n' \
  "'{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"system.ping\"}'" "$port"
printf '%s\n' '{"jsonrpc":"2.0","id":1,"method":"system.ping"}' | nc -q1 127.0.0.1 "$port"

# Assisted corner measurement (thesis ch. 5): the target board's top-right
# corner with every method, beside the simulator's ground truth (sim.truth,
# turned into the instrument frame with the station pose it reports).
printf '\n== The board'"'"'s top-right corner with every corner method, against the ground truth\n'
printf '$ tachyctl --unit rad corner METHOD 0.062419 1.524047 --face lower_left\n'
read -r truth_x truth_y truth_z < <(ctl --json call sim.truth | jq -r '
  .station as $s | ($s.heading_rad) as $h
  | (.corners[] | select(.name == "board_top_right") | .point) as $p
  | ($p.x - $s.position.x) as $rx | ($p.y - $s.position.y) as $ry
  | "\($rx * ($h | cos) - $ry * ($h | sin)) \($rx * ($h | sin) + $ry * ($h | cos)) \($p.z - $s.position.z)"')
printf '%-14s %9s %9s %9s %11s %11s %7s\n' method "x [m]" "y [m]" "z [m]" "error [mm]" "sigma [mm]" shots
printf '%-14s %9.4f %9.4f %9.4f\n' "ground truth" "$truth_x" "$truth_y" "$truth_z"
for method in direct nearby support_point support_line support_plane robust_line robust_plane; do
  result=$(ctl --json --unit rad corner "$method" 0.062419 1.524047 --face lower_left 2>&1) || true
  if ! jq -e '.point' >/dev/null 2>&1 <<<"$result"; then
    printf '%-14s %s\n' "$method" "$(jq -r '.error.code + ": " + .error.message' <<<"$result" 2>/dev/null || echo "$result")"
    continue
  fi
  read -r x y z sigma shots < <(jq -r '"\(.point.x) \(.point.y) \(.point.z) \(.sigma_m) \(.measurements | length)"' <<<"$result")
  awk -v m="$method" -v x="$x" -v y="$y" -v z="$z" -v s="$sigma" -v n="$shots" \
      -v tx="$truth_x" -v ty="$truth_y" -v tz="$truth_z" 'BEGIN {
    e = sqrt((x - tx) ^ 2 + (y - ty) ^ 2 + (z - tz) ^ 2)
    printf "%-14s %9.4f %9.4f %9.4f %11.2f %11.2f %7d\n", m, x, y, z, 1e3 * e, 1e3 * s, n }'
done
printf '\ndirect aims the beam at the corner itself: its footprint straddles the board and the wall\n'
printf 'behind (thesis fig. 5.1); the support methods intersect the view ray with a fitted line or plane.\n'
printf '\nRegistration to the CAD model is the next feature (see the issues).\n'
