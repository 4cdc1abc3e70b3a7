// A synthetic results database at lab scale, for query benchmarks and the scale tests
// (`rig db generate`): campaigns of repeated runs at the paper's rates on several modules and
// firmware versions over a year, every run with the full metric set of every estimator × init mode,
// and raw recordings kept for a fraction of them (the rest pruned, size and CRC kept, as a lab
// prunes old raw data).
//
// The values are DRAWN, not measured: a seeded model (error growing with rate, the estimators'
// ranking of the paper, a small firmware effect, log-normal scatter) so that queries and
// comparisons have realistic shapes. Every campaign says so in its notes and its rig_config
// ({"synthetic": true}); never mix such a file with real results. The raw recordings are valid
// module recording files (rest, seeded noise) that decode like downloaded ones.
//
// Written through db::Store (every stage its own transaction, every invariant kept:
// check_invariants() is empty), with synchronous=OFF since the file is disposable.
#pragma once

#include <cstdint>
#include <filesystem>

namespace imurig::results {

struct ScaleDatabaseOptions {
  std::int64_t runs = 10'000;            // run attempts in all (retries included)
  std::int64_t runs_per_campaign = 100;  // slots per campaign
  double raw_fraction = 0.01;            // runs whose recording bytes are kept
  double failure_fraction = 0.02;        // attempts that fail (each retried once)
  std::uint64_t seed = 1;
  double raw_record_s = 10.0;  // length of a kept raw recording (rest, 100 Hz)
};

struct ScaleDatabaseReport {
  std::int64_t campaigns = 0;
  std::int64_t runs = 0;
  std::int64_t failed_runs = 0;
  std::int64_t analyses = 0;
  std::int64_t metrics = 0;
  std::int64_t raw_recordings = 0;
  std::uintmax_t file_bytes = 0;
  double seconds = 0.0;
};

/// Writes a new database at `path`; throws std::runtime_error if the file exists, and
/// std::invalid_argument for options out of range (named).
ScaleDatabaseReport generate_scale_database(const std::filesystem::path& path,
                                            const ScaleDatabaseOptions& options = {});

}  // namespace imurig::results
