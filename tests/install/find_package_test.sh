#!/usr/bin/env bash
# Installs raycast into a temporary prefix and builds examples/embed against
# it with find_package(raycast), as a user embedding the library would.
set -euo pipefail
build_dir=$1
source_dir=$2
cxx_flags=${3:-}  # the flags raycast was built with (sanitizers must match)
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build_dir" --prefix "$prefix" >/dev/null
cmake -S "$source_dir/examples/embed" -B "$prefix/embed-build" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_CXX_FLAGS="$cxx_flags" >/dev/null
cmake --build "$prefix/embed-build" >/dev/null
out=$("$prefix/embed-build/embed")
echo "$out"
# The drilled cube: wall from -5 to -3, hole, wall from 3 to 5.
grep -q "inside from x = -5 to x = -3" <<<"$out"
grep -q "inside from x = 3 to x = 5" <<<"$out"
test -x "$prefix/bin/raycast"
