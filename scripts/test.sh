#!/usr/bin/env bash
# The whole test suite, as CI runs it: setup, the normal build's tests, the ASan/UBSan build's
# tests, the Cortex-M3 compile check of firmware-protocol/, and the deterministic fuzz-corpus replay.
# Long fuzzing and soak runs are separate: scripts/fuzz_replay.sh --long.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh

jobs=${IMURIG_JOBS:-$(nproc)}
passed=0
failed=0

run_ctest() {  # preset
  local preset=$1 log
  log=$(mktemp)
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  set +e
  ctest --preset "$preset" -j "$jobs" 2>&1 | tee "$log"
  local rc=${PIPESTATUS[0]}
  set -e
  # ctest's closing line: "100% tests passed, 0 tests failed out of 123"
  local line total bad
  line=$(grep -E 'tests passed, [0-9]+ tests failed out of [0-9]+' "$log" | tail -n 1)
  total=$(sed -E 's/.* out of ([0-9]+).*/\1/' <<<"$line")
  bad=$(sed -E 's/.*passed, ([0-9]+) tests failed.*/\1/' <<<"$line")
  rm -f "$log"
  if [ -z "$line" ]; then
    echo "test: ctest ($preset) printed no summary" >&2
    failed=$((failed + 1))
    return
  fi
  passed=$((passed + total - bad))
  failed=$((failed + bad))
  [ "$rc" -eq 0 ] || [ "$bad" -gt 0 ] || failed=$((failed + 1))
}

echo "== normal build (dev preset) =="
run_ctest dev
echo "== ASan + UBSan build (asan preset) =="
run_ctest asan

echo "== Cortex-M3 compile check =="
if bash firmware-protocol/check_cortex_m3.sh; then passed=$((passed + 1)); else failed=$((failed + 1)); fi

echo "== fuzz-corpus replay (fixed seed and run count) =="
if bash scripts/fuzz_replay.sh; then passed=$((passed + 1)); else failed=$((failed + 1)); fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
