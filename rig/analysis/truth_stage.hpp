// The truth stage of a stored run: the recording and the host's log (db rig_logs) → the truth
// reconstruction (truth_reconstruction.hpp) → one truth row, in one transaction. The campaign
// engine runs it right after the recording is stored; resume runs it on a run a crash left
// `recorded`; `rig analyze --truth` could rerun it from the same raw data at any time.
#pragma once

#include <optional>
#include <string>

#include "db/store.hpp"
#include "rig/analysis/truth_reconstruction.hpp"

namespace imurig::analysis {

struct TruthStageOptions {
  TruthOptions truth;            // b0_world_uT set: a known field (simulation); else magnetic north
  bool remove_hard_iron = true;  // circle fit on the motion before the heading is taken at rest
  std::string program_version;
};

struct TruthStageResult {
  db::TruthId id = 0;
  ReconstructedTruth truth;
};

/// Throws PipelineError (pipeline.hpp) naming the run when it has no recording or no rig log,
/// std::invalid_argument when the log or recording cannot give a truth.
TruthStageResult reconstruct_stored_truth(db::Store& store, db::RunId run,
                                          const TruthStageOptions& options);

}  // namespace imurig::analysis
