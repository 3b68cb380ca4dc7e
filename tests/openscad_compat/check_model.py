#!/usr/bin/env python3
"""One model of tests/data/openscad-compat: `raycast mass --facets openscad` of
MODEL.csg against the volume of openscad's own STL export in reference.tsv
(scripts/openscad_reference.sh), within 0.1 %. A model openscad finds empty
weighs 0 with a warning (and exit 1 under --strict).

  check_model.py RAYCAST DIR MODEL

Exit 77 (CTest's skip) where the model needs openscad at run time (hull,
minkowski, offset, text, a twisted extrusion: raycast has openscad mesh
them) and openscad is not installed."""
import json
import os
import re
import shutil
import subprocess
import sys

RELATIVE = 1e-3   # the 0.1 %
TOLERANCE = "1e-4"  # mass's own relative error, ten times inside the 0.1 %

raycast, directory, model = sys.argv[1:4]
rows = {}
with open(os.path.join(directory, "reference.tsv"), encoding="utf-8") as table:
    header = table.readline().rstrip("\n").split("\t")
    for line in table:
        fields = dict(zip(header, line.rstrip("\n").split("\t")))
        rows[fields["model"]] = fields
if model not in rows:
    sys.exit(f"{model}: not in reference.tsv (run scripts/openscad_reference.sh)")
row = rows[model]
expected = float(row["volume"])
csg = os.path.join(directory, model + ".csg")
text = open(csg, encoding="utf-8").read()
if re.search(r"\b(hull|minkowski|offset|text|surface|projection|roof)\(|twist = [^0]", text) and not shutil.which("openscad"):
    print(f"{model}: needs openscad to mesh it, and openscad is not installed: skipped")
    sys.exit(77)

command = [raycast, "mass", "--facets", "openscad", "--json", "--quiet", "--threads", "2",
           "--tolerance", TOLERANCE, csg]
run = subprocess.run(command, capture_output=True, text=True, check=False)
print(" ".join(command))
print(run.stderr, end="")
if run.returncode != 0:
    sys.exit(f"{model}: raycast exited {run.returncode}")
volume = json.loads(run.stdout)["volume"]["value"]
reason = row.get("reason", "")
print(f"{model}: raycast {volume!r}, openscad {expected!r}")
if expected == 0:
    if volume != 0:
        sys.exit(f"{model}: openscad's model is empty, raycast weighs {volume!r}")
    if "raycast: warning:" not in run.stderr:
        sys.exit(f"{model}: an empty model weighs 0 with a warning, and none was printed")
    strict = subprocess.run(command + ["--strict"], capture_output=True, text=True, check=False)
    if strict.returncode != 1:
        sys.exit(f"{model}: under --strict an empty model is an error (exit 1), got {strict.returncode}")
    sys.exit(0)
difference = abs(volume - expected) / abs(expected)
print(f"{model}: relative difference {difference:.3g}")
if difference > RELATIVE:
    if reason:
        print(f"{model}: a documented exception: {reason}")
        sys.exit(0)
    sys.exit(f"{model}: differs by {difference:.3g}, more than {RELATIVE}")
