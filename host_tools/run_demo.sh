#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The README's run command: sets up, builds the release preset and starts
# tachyd on the simulated instrument (built-in `lab` scene, `ms60-like`
# profile) on 127.0.0.1:7870. Stop it with Ctrl-C.
set -euo pipefail
cd "$(dirname "$0")/.."
host_tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
exec build/release/bin/tachyd "$@"
