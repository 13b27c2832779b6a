#!/usr/bin/env bash
# Install what is missing, build, run every test through CTest. Exit code = CTest's.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
posh_install_packages
posh_build
echo "== Running tests"
cd "$POSH_BUILD"
ctest --output-on-failure --timeout 600 -j "$(nproc 2>/dev/null || echo 2)"
