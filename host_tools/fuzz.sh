#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds the libFuzzer targets (the `fuzz` preset: clang, ASan + UBSan) and
# runs each on its seed corpus for a while.
#
#   host_tools/fuzz.sh [--seconds N] [--runs N] [TARGET...]
#
# TARGET is protocol_codec, mesh, profile or geocom_reply (default: all four);
# daemon_options and daemon_session need -DTACHY_FUZZ_APP=ON (see
# tests/fuzz/CMakeLists.txt). Each run starts from tests/fuzz/corpus/<target>/
# in a scratch copy, so the repository's corpus only changes by hand: add a
# finding there once it is fixed. Exits non-zero on the first crash, leak or
# sanitizer report; the reproducer is left in build/fuzz/findings/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=60
runs=""
targets=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    -h|--help) sed -n '3,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ ${#targets[@]} -gt 0 ]] || targets=(protocol_codec mesh profile geocom_reply)

command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is missing (host_tools/setup.sh installs it)" >&2; exit 2; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}"

build=build/fuzz
for target in "${targets[@]}"; do
  corpus=$(mktemp -d)
  cp -r "tests/fuzz/corpus/${target}/." "$corpus/"
  findings="$build/findings/$target"
  mkdir -p "$findings"
  limit=(-max_total_time="$seconds")
  [[ -n $runs ]] && limit=(-runs="$runs")
  echo "=== fuzz: ${target} (${runs:+$runs runs}${runs:-$seconds s})"
  log="$build/findings/${target}.log"
  if ! "$build/fuzz/fuzz_${target}" "${limit[@]}" -max_len=65536 -timeout=20 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "fuzz: ${target} FAILED; reproducer in $findings/" >&2
    rm -rf "$corpus"
    exit 1
  fi
  executions=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' || echo "?")
  echo "fuzz: ${target}: ${executions} executions, no findings"
  rm -rf "$corpus"
done
