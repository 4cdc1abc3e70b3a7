#include "rig/campaign/run_capture.hpp"

namespace imurig::campaign {

std::string_view to_string(RunFault::Stage stage) {
  switch (stage) {
    case RunFault::Stage::kDevices:
      return "devices";
    case RunFault::Stage::kConfigure:
      return "configure";
    case RunFault::Stage::kClockSync:
      return "clock_sync";
    case RunFault::Stage::kStart:
      return "start";
    case RunFault::Stage::kMotion:
      return "motion";
    case RunFault::Stage::kRecording:
      return "recording";
    case RunFault::Stage::kDownload:
      return "download";
  }
  return "?";
}

std::string_view to_string(RunFault::Kind kind) {
  switch (kind) {
    case RunFault::Kind::kDevice:
      return "device";
    case RunFault::Kind::kStage:
      return "stage";
    case RunFault::Kind::kModule:
      return "module";
    case RunFault::Kind::kLink:
      return "link";
    case RunFault::Kind::kInterrupted:
      return "interrupted";
  }
  return "?";
}

}  // namespace imurig::campaign
