#!/usr/bin/env bash
# The generated man pages: raycast.1 and one per command, each rendered by
# man -l with groff's warnings on and none given, each with its options.
#   tests/cli/man_pages_test.sh BUILD/share/man/man1
set -uo pipefail
dir=$1
command -v man >/dev/null || { echo "man-db is not installed (scripts/build.sh installs it)"; exit 1; }
shopt -s nullglob
pages=("$dir"/raycast*.1)
if [ ${#pages[@]} -lt 11 ]; then
  echo "expected raycast.1 and a page per command in $dir, found ${#pages[@]}"
  exit 1
fi
fail=0
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for page in "${pages[@]}"; do
  text=$(MANWIDTH=80 man --warnings -E UTF-8 -P cat -l "$page" 2>"$tmp")
  if [ -s "$tmp" ]; then
    echo "$page: $(cat "$tmp")"
    fail=1
  fi
  for section in NAME SYNOPSIS DESCRIPTION "EXIT STATUS" "SEE ALSO"; do
    grep -q "^$section" <<<"$text" || { echo "$page: no $section section"; fail=1; }
  done
done
render=$(MANWIDTH=200 man -P cat -l "$dir/raycast-render.1" 2>/dev/null)
for want in "raycast-render - Render" "--fov NUMBER" "--aa none|grid|jitter|adaptive" "--facets exact|openscad|auto" \
            "-o, --output FILE" "--size WIDTHxHEIGHT" "raycast(1)"; do
  grep -qF -- "$want" <<<"$render" || { echo "raycast-render(1) lacks '$want'"; fail=1; }
done
main=$(MANWIDTH=200 man -P cat -l "$dir/raycast.1" 2>/dev/null)
for page in "${pages[@]}"; do
  name=$(basename "$page" .1)
  [ "$name" = raycast ] && continue
  grep -qF "$name(1)" <<<"$main" || { echo "raycast(1) does not name $name(1)"; fail=1; }
done
[ $fail -eq 0 ] && echo "${#pages[@]} man pages render without warnings"
exit $fail
