#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# A help2man include file with a SUBCOMMANDS section: the --help of every
# subcommand of PROGRAM (nested ones too), as the program prints it, so the
# man page documents each subcommand's arguments and options.
#
#   packaging/subcommands_h2m.sh PROGRAM NAME OUTPUT
set -euo pipefail
program=$1 name=$2 output=$3

subcommands() {
  awk '/^Subcommands:/ { on = 1; next } /^[^ ]/ { on = 0 } on && /^  [a-z]/ { print $1 }'
}
# roff: a backslash is written \e, a line starting with . or ' is protected with \&.
roff_literal() {
  sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"
}

section() {
  local help sub
  for sub in $("$program" "$@" --help | subcommands); do
    help=$("$program" "$@" "$sub" --help)
    printf '.SS "%s"\n.nf\n' "$name $* $sub" | sed 's/  */ /g'
    roff_literal <<<"$help"
    printf '.fi\n'
    section "$@" "$sub"
  done
}

body=$(section)
[[ -n $body ]] || { echo "subcommands_h2m.sh: $name has no subcommands" >&2; exit 1; }
printf '[SUBCOMMANDS]\n%s\n' "$body" >"$output.tmp"
mv "$output.tmp" "$output"
