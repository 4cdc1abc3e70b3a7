#!/usr/bin/env bash
# Every estimator × BROAD trial with `rig estimate` defaults, scored by `rig evaluate`
# (docs/estimators.md, "Real recordings"). Usage: scripts/broad_table.sh RIG DATA_DIR OUT_DIR
set -euo pipefail
rig=$1
data=$2
out=$3
mkdir -p "$out"
for e in dcf pcf eskf eskf-adaptive eskf-lever rcf; do
  mkdir -p "$out/$e"
  for f in "$data"/*_truth.csv; do
    t=$(basename "$f" _truth.csv)
    "$rig" estimate --input "$data/$t.csv" --estimator "$e" --output "$out/$e/$t.csv" \
      > "$out/$e/$t.log" 2>&1 || echo "$e $t failed: $(tail -1 "$out/$e/$t.log")"
    cp "$f" "$out/$e/"
  done
  "$rig" evaluate --dir "$out/$e" --format csv > "$out/$e.scores.csv"
done
