// Subscribers of the campaign engine's records (engine_events.hpp): the store's event table, a
// console progress display, and a JSON-lines log.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>

#include "db/store.hpp"
#include "rig/campaign/engine_events.hpp"

namespace imurig::campaign {

/// Faults, interruptions and the campaign's start and end as rows of the store's event table,
/// with the rig time at which they happened.
class StoreEventLog final : public EngineSubscriber {
 public:
  explicit StoreEventLog(db::Store& store) : store_(store) {}
  void on_event(const EngineEvent& event) override;

 private:
  db::Store& store_;
};

/// Progress for the operator: a line per phase, stage and run end, with the time left in the
/// phase and the campaign's ETA; download rate. On a terminal the phase line is redrawn in place
/// (a countdown), elsewhere (a log file, CI) only whole lines are written.
class ConsoleProgress final : public EngineSubscriber {
 public:
  ConsoleProgress(std::ostream& out, bool terminal) : out_(out), terminal_(terminal) {}
  void on_event(const EngineEvent& event) override;

 private:
  std::ostream& out_;
  bool terminal_;
  double campaign_eta_s_ = 0.0;
  double campaign_start_s_ = 0.0;
  double last_download_print_s_ = -1e9;
};

/// Every record as one JSON object per line (flushed per line: a crash loses at most one).
class JsonLinesLog final : public EngineSubscriber {
 public:
  explicit JsonLinesLog(const std::filesystem::path& path);
  void on_event(const EngineEvent& event) override;

 private:
  std::ofstream out_;
};

}  // namespace imurig::campaign
