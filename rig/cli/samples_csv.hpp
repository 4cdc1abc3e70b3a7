// Per-sample output of `rig simulate --samples-csv DIR`: truth, estimate and errors of every gyro
// sample, one file per scenario, seed, estimator and init mode (the series behind the paper's
// Figs. 6 and 8).
#pragma once

#include <filesystem>

#include "rig/analysis/study.hpp"

namespace imurig::cli {

/// Writes one CSV per estimator run of `study_case` into `dir` (created if needed); floats in
/// shortest round-trip form. Throws std::runtime_error naming the file on an I/O failure.
void write_samples_csv(const std::filesystem::path& dir, const analysis::StudyCase& study_case);

}  // namespace imurig::cli
