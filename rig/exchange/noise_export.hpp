// `rig export noise`: the noise model of a static run (stored per sensor by the pipeline, each
// row a part of the project's noise JSON, rig/analysis/pipeline.cpp) merged back into one
// est::NoiseModel, for the Kalibr YAML and the project JSON writers (rig/io/noise_model_io.hpp).
#pragma once

#include "db/store.hpp"
#include "estimators/noise_model.hpp"

namespace imurig::exchange {

/// The newest "gyr" and "acc" noise models of `run`, merged. Throws std::runtime_error naming the
/// run when it has neither or only one of them (Kalibr needs both sensors), or when the stored
/// JSON does not read back (the reader's message is included).
est::NoiseModel stored_noise_model(db::Store& store, const db::RunRecord& run);

}  // namespace imurig::exchange
