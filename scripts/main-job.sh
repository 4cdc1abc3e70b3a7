#!/usr/bin/env bash
# The main job: set up, build (Release) and run the paper's simulation study on the simulated
# turntable + BNO055 (six scenarios, every estimator, both initialisation modes), printing the
# Table-5-style results and our metrics. Extra arguments go to `rig simulate`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target rig -j "${IMURIG_JOBS:-$(nproc)}"
exec ./build/release/rig/rig simulate "$@"
