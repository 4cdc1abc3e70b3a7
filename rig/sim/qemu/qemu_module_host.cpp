#include "rig/sim/qemu/qemu_module_host.hpp"

#include <stdexcept>

#include "rig/transport/serial_stream.hpp"

namespace imurig::sim {

QemuModuleHost::QemuModuleHost(rig::EventLoop& loop, const WorldConfig& world,
                               const TableAngleSource& table, QemuModuleConfig config)
    : world_(world, table) {
  if (rig::time_mode() != rig::TimeMode::kScaledWall || rig::time_scale() != 1.0) {
    throw std::logic_error(
        "the QEMU module runs on wall time: the rig clock must be scaled wall time at scale 1");
  }
  qemu_ = std::make_unique<QemuModule>(std::move(config));
  rig::SerialSettings feed;
  feed.path = qemu_->feed_pty();
  feed_port_ = rig::open_serial(loop, feed);
  feeder_ = std::make_unique<MotionFeeder>(loop, *feed_port_, world_);
}

QemuModuleHost::~QemuModuleHost() {
  feeder_.reset();
  if (feed_port_) feed_port_->close();
  feed_port_.reset();
  qemu_.reset();
}

}  // namespace imurig::sim
