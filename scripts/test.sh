#!/usr/bin/env bash
# The whole test suite, as CI runs it (the README's test command):
#   1. setup (Debian packages),
#   2. the optimised build (`dev` preset, GCC, -Werror) and every test in it,
#   3. the sanitizer build (`asan` preset: clang, ASan + UBSan, -Werror), which also builds the
#      libFuzzer targets, and its tests (all but the heavy ones named in CMakePresets.json, see
#      docs/development.md),
#   4. the Cortex-M3 compile check of firmware-protocol/,
#   5. the deterministic fuzz-corpus replay (from the asan tree),
# then a per-phase timing summary and one closing line `N passed, N failed`.
# Long fuzzing and soak runs are separate: scripts/fuzz_replay.sh --long.
set -euo pipefail
cd "$(dirname "$0")/.."

jobs=${IMURIG_JOBS:-$(nproc)}
# ccache (when installed) keyed on paths relative to the checkout, so a second clone or a switched
# branch reuses the objects; a cold run has an empty cache and does not depend on it.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
passed=0
failed=0
phase_names=()
phase_seconds=()
phase_results=()

# phase NAME COMMAND...: runs the command, records its wall time and whether it succeeded.
phase() {
  local name=$1 start rc
  shift
  echo "== $name =="
  start=$(date +%s.%N)
  set +e
  "$@"
  rc=$?
  set -e
  phase_names+=("$name")
  phase_seconds+=("$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {printf "%.1f", b - a}')")
  if [ "$rc" -eq 0 ]; then phase_results+=(ok); else phase_results+=("FAILED (exit $rc)"); fi
  return "$rc"
}

# ctest_counted PRESET: runs ctest and adds its counts to passed/failed.
ctest_counted() {
  local preset=$1 log line total bad rc
  log=$(mktemp)
  set +e
  ctest --preset "$preset" -j "$jobs" 2>&1 | tee "$log"
  rc=${PIPESTATUS[0]}
  set -e
  # ctest's closing line: "100% tests passed, 0 tests failed out of 123"
  line=$(grep -E 'tests passed, [0-9]+ tests failed out of [0-9]+' "$log" | tail -n 1)
  echo "slowest tests ($preset):"
  grep -E 'Test +#[0-9]+: .* sec$' "$log" | awk '{print $(NF-1), $4}' | sort -rn | head -n 8 |
    sed 's/^/  /'
  rm -f "$log"
  if [ -z "$line" ]; then
    echo "test: ctest ($preset) printed no summary" >&2
    failed=$((failed + 1))
    return 1
  fi
  total=$(sed -E 's/.* out of ([0-9]+).*/\1/' <<<"$line")
  bad=$(sed -E 's/.*passed, ([0-9]+) tests failed.*/\1/' <<<"$line")
  passed=$((passed + total - bad))
  failed=$((failed + bad))
  if [ "$rc" -ne 0 ] && [ "$bad" -eq 0 ]; then failed=$((failed + 1)); fi
  return "$rc"
}

count() {  # count COMMAND...: a check that counts as one test
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); return 1; fi
}

build_failed() {  # a build that fails counts as a failure and skips its tests
  failed=$((failed + 1))
  echo "test: the $1 build failed; its tests were not run" >&2
}

phase "setup" bash scripts/setup.sh

if phase "dev: configure" cmake --preset dev >/dev/null &&
  phase "dev: build" cmake --build --preset dev -j "$jobs"; then
  phase "dev: test" ctest_counted dev || true
else
  build_failed dev
fi

if phase "asan: configure" cmake --preset asan >/dev/null &&
  phase "asan: build (tests + fuzz targets)" cmake --build --preset asan -j "$jobs"; then
  phase "asan: test" ctest_counted asan || true
  phase "fuzz-corpus replay" count bash scripts/fuzz_replay.sh --no-build || true
else
  build_failed asan
fi

phase "cortex-m3 check" count bash firmware-protocol/check_cortex_m3.sh || true

echo
echo "== where the time went =="
total=0
for i in "${!phase_names[@]}"; do
  printf '  %-38s %7.1f s  %s\n' "${phase_names[$i]}" "${phase_seconds[$i]}" "${phase_results[$i]}"
  total=$(awk -v a="$total" -v b="${phase_seconds[$i]}" 'BEGIN {printf "%.1f", a + b}')
done
printf '  %-38s %7.1f s  (%.1f min)\n' "total" "$total" "$(awk -v a="$total" 'BEGIN {print a / 60}')"
echo
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
