#!/usr/bin/env bash
# The progress bar: drawn with the time left when stderr is a terminal (a
# pseudo-terminal from util-linux's script), never when it is a file, and
# not with --quiet.
#   tests/cli/progress_test.sh BUILD/raycast SOURCE_DIR
set -uo pipefail
raycast=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
# A second or more of work on one thread (the bar's first frame comes at 0.1 s, the time left after 0.3 s).
job="$raycast render $src/examples/ujoint.csg --size 320x240 --aa grid --samples 64 --threads 1 -o $tmp/a.png"
TERM=xterm script -qec "$job" /dev/null >"$tmp/tty.txt" 2>&1 || { echo "render under script failed"; cat "$tmp/tty.txt"; exit 1; }
grep -qE 'render \[#*\.*\] +[0-9]+%' "$tmp/tty.txt" || { echo "no progress bar on a terminal:"; cat -v "$tmp/tty.txt"; fail=1; }
grep -q ' left' "$tmp/tty.txt" || { echo "no time left on the bar:"; cat -v "$tmp/tty.txt"; fail=1; }
$job 2>"$tmp/err.txt" || { echo "render failed"; exit 1; }
[ -s "$tmp/err.txt" ] && { echo "stderr is a file, yet something was written:"; cat -v "$tmp/err.txt"; fail=1; }
TERM=xterm script -qec "$job --quiet" /dev/null >"$tmp/quiet.txt" 2>&1
grep -q 'render \[' "$tmp/quiet.txt" && { echo "--quiet, yet a bar:"; cat -v "$tmp/quiet.txt"; fail=1; }
[ $fail -eq 0 ] && echo "a bar on a terminal, none on a file or with --quiet"
exit $fail
