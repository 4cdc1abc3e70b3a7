// The QEMU module beside a simulated stage (`rig sim --module qemu`, `rig run --sim --module
// qemu`): QEMU running the firmware image (qemu_module.hpp), and the motion feed that tells its
// BNO055 what the sensor on the simulated stage feels (motion_feeder.hpp). One world: the feed
// samples the stage's own trajectory through TurntableWorld, on the same rig clock. Needs scaled
// wall time at scale 1 (QEMU runs on wall time): the constructor refuses anything else.
#pragma once

#include <memory>

#include "rig/sim/qemu/motion_feeder.hpp"
#include "rig/sim/qemu/qemu_module.hpp"
#include "rig/sim/turntable_world.hpp"
#include "rig/transport/byte_stream.hpp"
#include "rig/transport/event_loop.hpp"

namespace imurig::sim {

class QemuModuleHost {
 public:
  /// `table` must outlive the host. Throws std::logic_error unless the rig clock runs on wall
  /// time at scale 1, and what QemuModule throws.
  QemuModuleHost(rig::EventLoop& loop, const WorldConfig& world, const TableAngleSource& table,
                 QemuModuleConfig config);
  ~QemuModuleHost();

  QemuModule& qemu() { return *qemu_; }
  const MotionFeeder& feeder() const { return *feeder_; }
  const TurntableWorld& world() const { return world_; }

 private:
  TurntableWorld world_;
  std::unique_ptr<QemuModule> qemu_;
  std::unique_ptr<rig::ByteStream> feed_port_;
  std::unique_ptr<MotionFeeder> feeder_;
};

}  // namespace imurig::sim
