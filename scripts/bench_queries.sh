#!/usr/bin/env bash
# Wall time of the common `rig query` / `rig compare` commands on a large database, as a user
# sees it (process start, read-only open, query, output to /dev/null): min and median of N runs.
#
#   scripts/bench_queries.sh [DB] [RIG]   DB default /tmp/imurig-bench-scale-10000.db (made by
#                                         `rig db generate --out DB` when missing), RIG default
#                                         build/release/rig/rig; IMURIG_BENCH_REPEAT (default 30)
set -euo pipefail
cd "$(dirname "$0")/.."
db=${1:-/tmp/imurig-bench-scale-10000.db}
rig=${2:-build/release/rig/rig}
repeat=${IMURIG_BENCH_REPEAT:-30}
[ -x "$rig" ] || { echo "bench_queries: no $rig (build the release preset first)" >&2; exit 2; }
[ -f "$db" ] || "$rig" db generate --out "$db"

measure() {  # label, command...
  local label=$1; shift
  local times=()
  for _ in $(seq "$repeat"); do
    local start end
    start=$(date +%s%N)
    "$@" >/dev/null
    end=$(date +%s%N)
    times+=($(( (end - start) / 100000 )))  # 0.1 ms
  done
  mapfile -t sorted < <(printf '%s\n' "${times[@]}" | sort -n)
  local min=${sorted[0]} median=${sorted[$(( ${#sorted[@]} / 2 ))]}
  printf '%-58s min %5.1f ms  median %5.1f ms\n' "$label" "$(bc <<<"scale=1; $min/10")" \
    "$(bc <<<"scale=1; $median/10")"
}

echo "database: $db ($(du -h "$db" | cut -f1)), $repeat runs each, $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
measure "rig --help (process start only)" "$rig" --help
measure "query results --rate 90 --estimator eskf (csv)" \
  "$rig" query results --db "$db" --rate 90 --estimator eskf --format csv
measure "query results --rate 90 --estimator eskf (table)" \
  "$rig" query results --db "$db" --rate 90 --estimator eskf
measure "query results --rate 90 --estimator eskf --init paper" \
  "$rig" query results --db "$db" --rate 90 --estimator eskf --init paper --format csv
measure "query runs --rate 90 --module HZDR-M03" \
  "$rig" query runs --db "$db" --rate 90 --module HZDR-M03
measure "query runs --status failed,interrupted" \
  "$rig" query runs --db "$db" --status failed,interrupted
measure "compare scale-050 (estimator x rate)" "$rig" compare scale-050 --db "$db"
measure "compare scale-050 --layout paper" "$rig" compare scale-050 --db "$db" --layout paper
measure "compare --across firmware --rate 90 --estimator eskf" \
  "$rig" compare --db "$db" --across firmware --rate 90 --estimator eskf --init paper
