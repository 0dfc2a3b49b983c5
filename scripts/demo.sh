#!/usr/bin/env bash
# README command 1: builds the engines (installing what is missing) and runs the main job, an edmd
# cooling run of the seed paper's scene (studies/scenes/default.toml), into out/. Running it again
# replaces its own output (--overwrite).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
echo "demo: building edmd and softdem in build/ (first time: a few minutes)" >&2
GG_TARGETS="edmd softdem" "$here/scripts/setup.sh" "$here/build"
mkdir -p "$here/out"
"$here/build/edmd/edmd" run "$here/studies/scenes/default.toml" \
    --output "$here/out/default.h5" --summary "$here/out/default.json" --overwrite "$@"
echo "output: $here/out/default.h5 (H5MD), summary: $here/out/default.json"
