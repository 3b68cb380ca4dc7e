#!/usr/bin/env bash
# scripts/check_layers.py must refuse an include that goes up the layer
# graph: a copy of src/ where geometry includes csg (geometry is below csg).
set -euo pipefail
source_dir=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/cmake" "$work/scripts"
cp -r "$source_dir/src" "$work/src"
cp "$source_dir/cmake/layers.txt" "$work/cmake/"
python3 "$source_dir/scripts/check_layers.py" --root "$work"  # the copy as it is passes
echo '#include "csg/csg_tree.hpp"' >> "$work/src/geometry/mesh.cpp"
if out=$(python3 "$source_dir/scripts/check_layers.py" --root "$work" 2>&1); then
  echo "the upward include was not refused" >&2
  exit 1
fi
echo "$out"
grep -q "src/geometry/mesh.cpp:.*geometry may not include csg/csg_tree.hpp" <<<"$out"
