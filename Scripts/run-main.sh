#!/usr/bin/env bash
# Installs what is missing, builds in Release, and runs the main job on the built-in phantoms,
# writing its results into <repo>/results (or the folder given with --output).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"
"$repo/Scripts/setup.sh"
plugin="$(find "$build_dir" -name FoldRemoval.so -path '*plugins/FoldRemoval/*' | head -n 1)"
export FOLDREMOVAL_PLUGIN="$plugin"
exec xvfb-run -a -s "-screen 0 1280x1024x24" \
  pvbatch --force-offscreen-rendering "$repo/Scripts/main_job.py" --output "$repo/results" "$@"
