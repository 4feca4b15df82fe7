# SPDX-License-Identifier: Apache-2.0
# bash completion of tachyctl: subcommands, options and option values. They
# are read from tachyctl's own --help at completion time (CLI11's layout), so
# the completion never lists a command the installed tachyctl does not have.

# The help text of tachyctl's subcommand path "$@".
_tachyctl_help() {
  "${_tachyctl_program:-tachyctl}" "$@" --help 2>/dev/null
}

# Names in the help's "Subcommands:" section.
_tachyctl_subcommands() {
  awk '/^Subcommands:/ { on = 1; next } /^[^ ]/ { on = 0 } on && /^  [a-z]/ { print $1 }'
}

# Option names (long and short) in the help's "Options:" section.
_tachyctl_options() {
  awk '/^Options:/ { on = 1; next } /^[^ ]/ { on = 0 }
       on && /^  -/ { n = split($1, names, ","); for (i = 1; i <= n; i++) print names[i] }'
}

# The help line of option $1 when it takes a value ("  --mode TEXT:{…}=…").
_tachyctl_valued_option() {
  grep -E -- "^  (-[A-Za-z],)?$1 [A-Z]" | head -n 1
}

_tachyctl() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD - 1]}
  local _tachyctl_program=${COMP_WORDS[0]}
  local -a path=()
  local help word i skip=0
  help=$(_tachyctl_help)
  for ((i = 1; i < COMP_CWORD; i++)); do
    word=${COMP_WORDS[i]}
    if ((skip)); then skip=0; continue; fi
    if [[ $word == -* ]]; then
      [[ $word != *=* && -n $(_tachyctl_valued_option "$word" <<<"$help") ]] && skip=1
      continue
    fi
    if _tachyctl_subcommands <<<"$help" | grep -qx -- "$word"; then
      path+=("$word")
      help=$(_tachyctl_help "${path[@]}")
    fi
  done

  local line
  if [[ $prev == -* ]] && line=$(_tachyctl_valued_option "$prev" <<<"$help") && [[ -n $line ]]; then
    local values
    # An enumeration, "ENUM:value in {deg->0,…}" or "TEXT:{csv,json}", else a file name.
    values=$(sed -nE 's/.*value in \{([^}]*)\}.*/\1/p; t; s/.*:\{([^}]*)\}.*/\1/p' <<<"$line" |
             tr ',' '\n' | sed -E 's/->.*//')
    if [[ -n $values ]]; then
      mapfile -t COMPREPLY < <(compgen -W "$values" -- "$cur")
    else
      mapfile -t COMPREPLY < <(compgen -f -- "$cur")
    fi
    return
  fi
  if [[ $cur == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$(_tachyctl_options <<<"$help")" -- "$cur")
  else
    mapfile -t COMPREPLY < <(compgen -W "$(_tachyctl_subcommands <<<"$help")" -- "$cur")
  fi
}
complete -F _tachyctl tachyctl
