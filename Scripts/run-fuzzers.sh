#!/usr/bin/env bash
# Builds the libFuzzer targets of the VTK-free Core entry points (Testing/Fuzz) with Clang,
# ASan and UBSan in their own folder, and runs each for a fixed time or number of runs.
#   BUILD_DIR     build folder (default: <repo>/build-fuzz)
#   JOBS          parallel build jobs (default: number of cores)
#   FUZZ_SECONDS  time per target (default 60)
#   FUZZ_RUNS     if set, a number of runs per target instead of a time
#   FUZZ_TARGETS  which targets (default: all: TriangleMesh SurfaceCurvature Flatten
#                 QuasistaticStretch FeatureMetrics EdgeCollapse CapFlip)
# Each target starts from the seeds the build writes (small Fold Phantoms, see
# Testing/Fuzz/MakeFuzzSeeds.cpp) plus its saved reproducers, and keeps the inputs it finds
# interesting in <build>/Corpus/<target> (not committed). A crash, a sanitizer report, a failed
# invariant, a run over 10 s (60 s for the stretch) or 2 GB is a finding: its input is written to
# <build>/Findings/<target>/ and the script exits non-zero at the end. Reproduce one with
#   <build>/bin/Fuzz<target> <input file>
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build-fuzz}"
jobs="${JOBS:-$(nproc)}"
seconds="${FUZZ_SECONDS:-60}"
targets=(${FUZZ_TARGETS:-TriangleMesh SurfaceCurvature Flatten QuasistaticStretch FeatureMetrics EdgeCollapse CapFlip})

# Core needs only Eigen, CHOLMOD (with OpenBLAS) and GoogleTest; libFuzzer comes with Clang.
packages=(build-essential cmake clang libclang-rt-dev libeigen3-dev libsuitesparse-dev libopenblas0-pthread
  libgtest-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [ "$(id -u)" -ne 0 ]; then
    echo "run-fuzzers: missing packages: ${missing[*]}; run as root to install them." >&2
    exit 1
  fi
  echo "run-fuzzers: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S "$repo" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DFOLDREMOVAL_BUILD_PLUGIN=OFF -DFOLDREMOVAL_BUILD_FUZZERS=ON
cmake --build "$build_dir" -j "$jobs"

if [ -n "${FUZZ_RUNS:-}" ]; then
  budget=(-runs="$FUZZ_RUNS")
else
  budget=(-max_total_time="$seconds")
fi
status=0
summary=()
for target in "${targets[@]}"; do
  corpus="$build_dir/Corpus/$target"
  findings="$build_dir/Findings/$target"
  mkdir -p "$corpus" "$findings"
  inputs=("$corpus" "$build_dir/Testing/Fuzz/Seeds/$target")
  [ -d "$repo/Testing/Fuzz/Reproducers/$target" ] && inputs+=("$repo/Testing/Fuzz/Reproducers/$target")
  log="$build_dir/Fuzz$target.log"
  echo "run-fuzzers: Fuzz$target ${budget[*]} (log: $log)"
  # Leaks are checked too (detect_leaks=1 is compiled in); -rss_limit_mb bounds memory.
  # A run over 10 s is a finding, 60 s for the stretch: its Newton iterations are bounded
  # (load steps x refinements x iterations) but each assembles projected 12x12 hinge
  # stiffnesses, about 100 times slower under ASan, UBSan and coverage than in a Release build.
  timeout=10
  [ "$target" = QuasistaticStretch ] && timeout=60
  if "$build_dir/bin/Fuzz$target" "${budget[@]}" -timeout=$timeout -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$findings/" "${inputs[@]}" >"$log" 2>&1; then
    result=ok
  else
    result="FINDING (see $log and $findings)"
    status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  summary+=("$(printf '%-20s %10s runs %8s/s  corpus %5s  %s' "$target" "${runs:-?}" "${rate:-?}" \
    "$(find "$corpus" -type f | wc -l)" "$result")")
done
printf '%s\n' "run-fuzzers: summary" "${summary[@]}"
exit $status
