#!/usr/bin/env bash
# bash completion of raycast, as a user's shell runs it: `complete -p raycast`,
# commands (raycast ren<TAB>), flags (raycast render --fo<TAB>), choices,
# file types, and every command's flags against its --help.
#   tests/cli/completion_test.sh BUILD/share BUILD/raycast
set -uo pipefail
share=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
raycast=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
export LC_ALL=C
[ -r /usr/share/bash-completion/bash_completion ] || { echo "bash-completion is not installed"; exit 1; }
# shellcheck disable=SC1091
source /usr/share/bash-completion/bash_completion
# shellcheck disable=SC1091
source "$share/bash-completion/completions/raycast"
fail=0
spec=$(complete -p raycast) || { echo "complete -p raycast: no completion"; exit 1; }
[[ $spec == *"-F _raycast"* ]] || { echo "unexpected: $spec"; fail=1; }

# What TAB offers after the words given (the last one is the word being completed).
offers() {
  COMP_WORDS=("$@")
  COMP_CWORD=$(($# - 1))
  COMP_LINE="$*"
  COMP_POINT=${#COMP_LINE}
  COMPREPLY=()
  _raycast raycast "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD - 1]}"
  printf '%s\n' "${COMPREPLY[@]}" | sort | tr '\n' ' ' | sed 's/ $//'
}
expect() {
  local want=$1
  shift
  local got
  got=$(offers "$@")
  if [ "$got" != "$want" ]; then
    echo "completing '$*': expected '$want', got '$got'"
    fail=1
  fi
}
expect "render" raycast ren
expect "--fov" raycast render --fo
expect "grid" raycast render --aa g
expect "exact" raycast mass --facets e
expect "mass maze" raycast ma
expect "--help --version" raycast --
expect "" raycast render --fov ""

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/parts"
touch "$tmp/a.csg" "$tmp/b.scad" "$tmp/c.txt" "$tmp/d.nrrd"
cd "$tmp" || exit 1
expect "a.csg b.scad parts" raycast render ""
expect "a.csg b.scad c.txt d.nrrd parts" raycast render -o ""
expect "d.nrrd parts" raycast volume ""

# Every command's flags are those its --help lists.
count=0
for cmd in $("$raycast" --help | sed -n '/^Subcommands:/,$p' | awk 'NR > 1 && NF { print $1 }'); do
  from_help=$("$raycast" "$cmd" --help | grep -oE '^ +(-[a-zA-Z],)?--[a-z][a-z-]*(,--[a-z][a-z-]*)*' |
              tr ',' '\n' | sed 's/^ *//' | sort | tr '\n' ' ' | sed 's/ $//')
  offered=$(offers raycast "$cmd" -)
  if [ "$from_help" != "$offered" ]; then
    echo "raycast $cmd: --help lists '$from_help'"
    echo "raycast $cmd: completion offers '$offered'"
    fail=1
  fi
  # zsh's file has the same flags for the command.
  zsh_flags=$(awk -v c="    $cmd)" '$0 == c { on = 1; next } on && /^    [a-z]+\)$/ { on = 0 } on' \
                "$share/zsh/site-functions/_raycast" | grep -oE "^ +'\*?-{1,2}[a-zA-Z][a-z-]*" |
              sed -E "s/^ +'\*?//" | sort -u | tr '\n' ' ' | sed 's/ $//')
  if [ "$from_help" != "$zsh_flags" ]; then
    echo "raycast $cmd: zsh offers '$zsh_flags'"
    fail=1
  fi
  count=$((count + 1))
done
[ "${count:-0}" -ge 10 ] || { echo "expected 10 or more commands in raycast --help, found ${count:-0}"; fail=1; }

# zsh, where it is installed (scripts/build.sh installs it): the file parses,
# and TAB in an interactive zsh completes a command and a flag.
if command -v zsh >/dev/null; then
  zsh -n "$share/zsh/site-functions/_raycast" || { echo "_raycast: zsh syntax error"; fail=1; }
  for pair in "raycast ren|raycast render " "raycast render --fo|raycast render --fov=" "raycast render --aa=g|raycast render --aa=grid"; do
    typed=${pair%%|*}
    want=${pair#*|}
    line=$(timeout 30 zsh -f "$here/zsh_complete.zsh" "$share" "$typed" | sed 's/\x1b\[[0-9;?]*[a-zA-Z]//g' | tr -d '\r\b')
    if [[ $line != *"$want"* ]]; then
      echo "zsh: completing '$typed': expected '$want' in: $line"
      fail=1
    fi
  done
fi
[ $fail -eq 0 ] && echo "bash completion: commands, flags, choices and file types as --help lists them"
exit $fail
