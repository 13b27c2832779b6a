#!/usr/bin/env bash
# Install what is missing, build, then run the main demo: the dynamic narrow passage online with
# POSH and with GPMP2, each episode written as an animated SVG to out/.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
posh_install_packages
posh_build
cd "$POSH_ROOT"
mkdir -p out
POSH="$POSH_BUILD/posh"
echo "== Validating every scene in scenes/"
"$POSH" scene validate scenes/*.yaml
"$POSH" scene draw scenes/narrow_passage.yaml --svg out/narrow_passage.svg >/dev/null
# Run 1 of the scene's Monte-Carlo runs: the typical outcome of the shipped settings (over runs
# 0-4 POSH succeeds in 5, GPMP2 in 1: docs/results/paper.md; run 0 is GPMP2's one success).
for planner in POSH GPMP2; do
  echo
  echo "== narrow_passage online with $planner"
  "$POSH" run scenes/narrow_passage.yaml --planner "$planner" --seed 1 \
    --svg "out/narrow_passage_${planner}.svg" --json "out/narrow_passage_${planner}.json"
done
echo
echo "== building: POSH crossing a corridor of recorded people (occupancy map + tracks)"
"$POSH" run scenes/building.yaml --planner POSH --seed 0 \
  --svg out/building_POSH.svg --json out/building_POSH.json
echo
echo "Pictures (open in a browser; the episodes are animated):"
echo "  $POSH_ROOT/out/narrow_passage.svg         the scene at t = 0"
# What an episode's JSON says happened, in a few words.
outcome() {
  local json=$1
  field() { grep -o "\"$1\":[^,}]*" "$json" | head -1 | cut -d: -f2; }
  if [ "$(field success)" = true ]; then
    echo "at the goal after $(field time_to_goal) s, no collision"
  elif [ "$(field collided)" = true ]; then
    echo "collided"
  else
    printf '%.1f m short of the goal at the end\n' "$(field final_goal_distance)"
  fi
}
echo "  $POSH_ROOT/out/narrow_passage_POSH.svg    POSH, several homotopy classes: $(outcome out/narrow_passage_POSH.json)"
echo "  $POSH_ROOT/out/narrow_passage_GPMP2.svg   GPMP2, one chain: $(outcome out/narrow_passage_GPMP2.json)"
echo "  $POSH_ROOT/out/building_POSH.svg         POSH through the building's corridor of walking people"
