#!/usr/bin/env bash
# Builds FoldRemoval (plugin, Core, tests) with AddressSanitizer + UndefinedBehaviorSanitizer in
# its own folder and runs the whole test suite there (see README, "Sanitizers and fuzzing").
#   BUILD_DIR   build folder (default: <repo>/build-asan)
#   JOBS        parallel build jobs (default: number of cores)
#   SANITIZERS  FOLDREMOVAL_SANITIZE value (default: address;undefined)
# Extra arguments go to ctest (e.g. -L unit, -R Flatten, -j2). Exit status non-zero when a test
# fails, which includes every sanitizer report: ASan and UBSan end the process with an error.
#
# How the ParaView tests run: pvbatch, pvpython and paraview are not instrumented, so the tests
# start them with LD_PRELOAD=<the compiler's libasan> (the ASan runtime must be loaded first)
# and ASAN_OPTIONS=detect_leaks=0:... (ParaView, Python and Qt leave memory behind at exit by
# design). Our own executables (FoldRemovalCoreTests, TestLumenSurfaceAnalytic) run with
# LeakSanitizer on: a leak in Core, or in the VTK filters composed in a plain VTK pipeline,
# fails them. Debian's VTK is built without VTK_DEBUG_LEAKS, so vtkDebugLeaks reports nothing.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build-asan}"
sanitizers="${SANITIZERS:-address;undefined}"

# The sanitizer runtimes of GCC 12 (normally already there with build-essential).
extra=(libasan8 libubsan1)
missing=()
for p in "${extra[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [ "$(id -u)" -ne 0 ]; then
    echo "run-sanitizers: missing packages: ${missing[*]}; run as root to install them." >&2
    exit 1
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Packages, configure and build, in the sanitizer folder.
BUILD_DIR="$build_dir" CMAKE_ARGS="-DFOLDREMOVAL_SANITIZE=$sanitizers ${CMAKE_ARGS:-}" "$repo/Scripts/setup.sh"

cd "$build_dir"
# As Scripts/run-tests.sh: one X server for the whole run, -noreset, a random display number.
exec xvfb-run -a -n $((100 + RANDOM % 800)) -s "-screen 0 1280x1024x24 -noreset" \
  ctest --output-on-failure "$@"
