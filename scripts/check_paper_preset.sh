#!/usr/bin/env bash
# Checks that config/paper.yaml still gives the paper's contrast on the committed scenes, runs
# 0-19 (docs/benchmarks.md, "The paper's protocol"; issue 21 item 6):
#   narrow passage: POSH 100 %, GPMP2 and GPMPGraph <= 20 % each (also tests/bench's PaperPreset);
#   13 forests, 20 runs (260 episodes per planner): POSH above GPMP2 and above GPMPGraph.
# GPMPGraph above GPMP2, the rest of the paper's forest order, is printed but not checked: the
# preset does not hold it (16.2 against 17.7 % when it was written, within the noise).
# Uses an existing build ($POSH_BUILD, default build/). About 2 min on one thread; THREADS=2
# halves it (the outcome does not depend on the thread count). Exit code 0 = the contrast holds.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$POSH_ROOT"
POSH="$POSH_BUILD/posh"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
common=(--config config/paper.yaml --planners POSH,GPMP2,GPMPGraph --runs 20
        --threads "${THREADS:-1}" --quiet --no-limit)
"$POSH" bench "${common[@]}" --scenes scenes/narrow_passage.yaml --json "$out/passage.json" >/dev/null
"$POSH" bench "${common[@]}" --scenes scenes/forest_*.yaml --json "$out/forest.json" >/dev/null
/usr/bin/python3 - "$out/passage.json" "$out/forest.json" <<'PY'
import json, sys
def rates(path):
    return {t["planner"]: t["success_rate"] for t in json.load(open(path))["totals"]}
passage, forest = rates(sys.argv[1]), rates(sys.argv[2])
show = lambda r: ", ".join(f"{p} {100 * v:.1f} %" for p, v in r.items())
print("narrow passage, runs 0-19:", show(passage))
print("forests, runs 0-19:       ", show(forest))
checks = [
    ("narrow passage: POSH 100 %", passage["POSH"] == 1.0),
    ("narrow passage: GPMP2 <= 20 %", passage["GPMP2"] <= 0.2),
    ("narrow passage: GPMPGraph <= 20 %", passage["GPMPGraph"] <= 0.2),
    ("forests: POSH above GPMP2", forest["POSH"] > forest["GPMP2"]),
    ("forests: POSH above GPMPGraph", forest["POSH"] > forest["GPMPGraph"]),
]
for name, ok in checks:
    print(("ok      " if ok else "FAILED  ") + name)
held = forest["GPMPGraph"] >= forest["GPMP2"]
print(("holds   " if held else "not held") + " forests: GPMPGraph >= GPMP2 (not checked)")
sys.exit(0 if all(ok for _, ok in checks) else 1)
PY
