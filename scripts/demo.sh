#!/usr/bin/env bash
# Install what is missing, build, then run the main demo and write its picture to out/.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
posh_install_packages
posh_build
cd "$POSH_ROOT"
mkdir -p out
POSH="$POSH_BUILD/posh"
echo "== Validating every scene in scenes/"
"$POSH" scene validate scenes/*.yaml
echo "== Drawing narrow_passage"
"$POSH" scene draw scenes/narrow_passage.yaml --svg out/narrow_passage.svg
echo "Picture written to $POSH_ROOT/out/narrow_passage.svg"
