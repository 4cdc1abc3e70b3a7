#!/usr/bin/env bash
# Builds the libFuzzer targets (in the `asan` preset's tree: clang, ASan + UBSan) and runs each one
# over a copy of its committed corpus tests/fuzz/corpus/<name>/ (a target fuzz_<name>).
#
#   scripts/fuzz_replay.sh              deterministic replay, as CI runs it: -seed=1 -runs=20000
#   scripts/fuzz_replay.sh --long       soak: each target for IMURIG_FUZZ_SECONDS (default 600) s
#   scripts/fuzz_replay.sh --no-build   replay without building first (scripts/test.sh has built
#                                       the whole asan tree already)
#
# The corpus is copied to a temporary directory first, because libFuzzer adds the inputs it finds
# to its corpus directory and the committed corpus must not change. Crash inputs are written to
# build/asan/fuzz-artifacts/. Prints one summary line per target; exits non-zero on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."

mode=replay
build=1
for arg in "$@"; do
  case "$arg" in
    --long) mode=long ;;
    --no-build) build=0 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fuzz_replay: unknown argument '$arg' (expected --long or --no-build)" >&2; exit 2 ;;
  esac
done

jobs=${IMURIG_JOBS:-$(nproc)}
if [ "$build" -eq 1 ]; then
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$jobs" --target fuzz_all  # only the fuzz targets
fi

bin_dir=build/asan/tests/fuzz
artifacts=build/asan/fuzz-artifacts
mkdir -p "$artifacts"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

mapfile -t targets < <(find "$bin_dir" -maxdepth 1 -type f -name 'fuzz_*' -perm -u+x | sort)
if [ "${#targets[@]}" -eq 0 ]; then
  echo "fuzz_replay: no fuzz targets in $bin_dir" >&2
  exit 1
fi

if [ "$mode" = long ]; then
  budget=(-max_total_time="${IMURIG_FUZZ_SECONDS:-600}")
else
  budget=(-runs=20000)
fi

failed=0
for target in "${targets[@]}"; do
  name=$(basename "$target")
  corpus=tests/fuzz/corpus/${name#fuzz_}
  if [ ! -d "$corpus" ]; then
    echo "$name: FAILED (no corpus directory $corpus)"
    failed=$((failed + 1))
    continue
  fi
  seeds=$(find "$corpus" -type f | wc -l)
  mkdir -p "$work/$name"
  cp -R "$corpus/." "$work/$name/"
  log=$work/$name.log
  set +e
  "$target" -seed=1 "${budget[@]}" -print_final_stats=1 \
    -artifact_prefix="$artifacts/$name-" "$work/$name" >"$log" 2>&1
  rc=$?
  set -e
  # libFuzzer's closing lines: "Done 20000 runs in 3 second(s)" and "#20000 DONE cov: … ft: …".
  runs=$(grep -Eo 'Done [0-9]+ runs' "$log" | tail -n 1 | grep -Eo '[0-9]+' || true)
  cov=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n 1 | grep -Eo 'cov: [0-9]+ ft: [0-9]+' || true)
  if [ "$rc" -eq 0 ] && [ -n "$runs" ]; then
    echo "$name: ok ($runs runs, seed 1, $seeds seed inputs, ${cov:-no coverage line})"
  else
    echo "$name: FAILED (exit $rc; artifacts in $artifacts/) — last lines of its log:"
    tail -n 40 "$log" | sed 's/^/    /'
    failed=$((failed + 1))
  fi
done

[ "$failed" -eq 0 ]
