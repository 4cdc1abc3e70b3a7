#!/usr/bin/env bash
# The main job: set up, build (Release) and run the paper's campaign (sequences/table4.toml, its
# Table 4: five runs at 18 to 270 °/s) on the simulated rig — simulated Zaber stage and simulated
# module behind the real drivers and protocol, virtual time — into the SQLite file rig.db, then
# print the results table (runs × estimators, the paper's metrics and ours). A fresh rig.db each
# time (the previous one is kept as rig.db.previous). Extra arguments go to `rig run`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
cmake --preset release >/dev/null
cmake --build --preset release --target rig -j "${IMURIG_JOBS:-$(nproc)}"
if [ -e rig.db ]; then
  mv -f rig.db rig.db.previous
  rm -f rig.db-wal rig.db-shm
fi
exec ./build/release/rig/rig run table4 --sim --db rig.db "$@"
