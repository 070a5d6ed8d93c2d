#!/usr/bin/env bash
# The README's flagship command: install what is missing, build, run a granular column collapse (mu(I), a = 2,
# the paper's resolution) and print its runout next to the Lube et al. (2005) law.
# It runs at 32 particles across the column (2048 particles; ~20 s on one core); the paper's 64 across (8192 particles)
# runs to rest too but takes ~140 s (docs/validation.md, resolution). Extra arguments are passed to `talus run` and
# replace that default, e.g.
#   bash scripts/run.sh --set scene.resolution=64 --set rheology.type=mohr_coulomb
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build=${TALUS_BUILD_DIR:-build}
args=("$@")
(( ${#args[@]} )) || args=(--set scene.resolution=32)
exec "$build/bin/talus" run examples/collapse/column_collapse.yaml --output results/flagship --overwrite "${args[@]}"
