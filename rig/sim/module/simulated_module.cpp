#include "rig/sim/module/simulated_module.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <random>
#include <stdexcept>

#include "firmware-protocol/firmware/module.hpp"
#include "firmware-protocol/tick_extender.hpp"
#include "rig/sim/module/sim_cpu.hpp"
#include "rig/sim/module/simulated_bno055.hpp"
#include "rig/sim/module/simulated_storage.hpp"
#include "rig/sim/normal.hpp"
#include "rig/sim/turntable_world.hpp"

namespace imurig::sim {
namespace {

using rig::RigClock;
using TimePoint = RigClock::time_point;
using Nanos = std::chrono::nanoseconds;

// Bytes the device may have handed to USB and the host not yet read before SerialUSB.write
// stops accepting more (the host's buffering; the link is then backpressured).
constexpr std::size_t kTxWindow = 64 * 1024;
// While the link is down (disconnect), the device end is read again after this long.
constexpr auto kLinkRetry = std::chrono::milliseconds(5);
constexpr std::uint64_t kModuleIdStream = 9000;
constexpr std::uint64_t kStorageSeedStream = 9100;

const ScriptedProfile& rest_profile() {
  static const ScriptedProfile profile({ProfilePhase::rest(1.0)});
  return profile;
}

fw::ModuleId module_id_of(const SimulatedModuleConfig& c) {
  if (std::any_of(c.module_id.begin(), c.module_id.end(), [](std::uint8_t b) { return b != 0; })) {
    return c.module_id;
  }
  std::mt19937_64 rng(derive_seed(c.seed, kModuleIdStream));
  fw::ModuleId id{};
  for (std::size_t i = 0; i < id.size(); i += 8) {
    const std::uint64_t v = rng();
    for (std::size_t k = 0; k < 8; ++k) id[i + k] = static_cast<std::uint8_t>(v >> (8 * k));
  }
  return id;
}

SimulatedBno055Config bno_config(const SimulatedModuleConfig& c) {
  SimulatedBno055Config b;
  b.imu = c.sim.imu;
  b.clock_ppm = c.clock_ppm;
  b.seed = c.seed;
  b.chip_id = c.sensor_chip_id;
  b.temperature_c = c.sensor_temperature_c;
  b.i2c_byte = c.costs.i2c_byte;
  return b;
}

const SimulatedModuleConfig& validated(const SimulatedModuleConfig& c) {
  if (c.storage_dir.empty()) {
    throw std::invalid_argument("SimulatedModuleConfig.storage_dir must name a directory");
  }
  if (!std::isfinite(c.clock_ppm) || std::abs(c.clock_ppm) >= 1e4) {
    throw std::invalid_argument("SimulatedModuleConfig.clock_ppm must be finite and |ppm| < 1e4");
  }
  if (c.storage_capacity_bytes < 64 * 1024) {
    throw std::invalid_argument("SimulatedModuleConfig.storage_capacity_bytes must be >= 64 KiB");
  }
  if (!(c.costs.storage_spike_probability >= 0.0 && c.costs.storage_spike_probability <= 1.0)) {
    throw std::invalid_argument(
        "SimulatedModuleConfig.costs.storage_spike_probability must be in [0, 1]");
  }
  return c;
}

}  // namespace

struct SimulatedModule::Impl {
  // ---- the HAL of the firmware core, on simulated hardware ----
  class ClockHal final : public fw::hal::Clock {
   public:
    explicit ClockHal(Impl& m) : m_(m) {}
    std::uint32_t now_us() override { return m_.tick32(m_.cpu.now()); }
    void delay_us(std::uint32_t us) override { m_.cpu.charge(std::chrono::microseconds(us)); }

   private:
    Impl& m_;
  };
  class TimerHal final : public fw::hal::SampleTimer {
   public:
    explicit TimerHal(Impl& m) : m_(m) {}
    void arm(std::uint32_t tick) override { m_.arm(tick); }
    void disarm() override { m_.disarm(); }
    // Firmware slices run atomically on the host (one handler each), so the sample interrupt
    // can never fall inside a locked section: nothing to mask.
    void lock() override { ++m_.lock_depth; }
    void unlock() override { --m_.lock_depth; }

   private:
    Impl& m_;
  };
  class LinkHal final : public fw::hal::SerialLink {
   public:
    explicit LinkHal(Impl& m) : m_(m) {}
    std::size_t read(std::span<std::uint8_t> out) override { return m_.link_read(out); }
    std::size_t write(std::span<const std::uint8_t> data) override { return m_.link_write(data); }

   private:
    Impl& m_;
  };
  class TraceHal final : public fw::hal::Trace {
   public:
    explicit TraceHal(Impl& m) : m_(m) {}
    void imu_sample(std::uint32_t slot, std::uint32_t read) override { m_.on_sample(slot, read); }
    void imu_slots_missed(std::uint32_t count) override { m_.stats.missed_slots += count; }

   private:
    Impl& m_;
  };

  struct TxChunk {
    TimePoint release;  // when the firmware's write of it completed (module CPU time)
    std::vector<std::uint8_t> bytes;
  };

  Impl(rig::EventLoop& l, std::unique_ptr<rig::ByteStream> s, SimulatedModuleConfig c)
      : loop(l),
        stream(std::move(s)),
        config(std::move(validated(c))),
        world(config.sim.world, config.table != nullptr ? *config.table : rest_profile()),
        bno(cpu, world, bno_config(config)),
        storage(cpu, config.storage_dir, config.storage_capacity_bytes, config.costs,
                derive_seed(config.seed, kStorageSeedStream)),
        clock_hal(*this),
        timer_hal(*this),
        link_hal(*this),
        trace_hal(*this),
        hal{clock_hal, timer_hal, bno, storage, link_hal, &trace_hal},
        main_timer(l),
        isr_timer(l),
        tx_timer(l),
        power_timer(l),
        rx_retry_timer(l) {
    if (!stream) throw std::invalid_argument("SimulatedModule: device_end is null");
    options.module_id = module_id_of(config);
    options.sampling_in_interrupt = config.sampling == SamplingContext::kTimerInterrupt;
    if (!options.sampling_in_interrupt) {
      // Without the interrupt every slice must fit into a sample period's slack: smaller reads
      // and writes per slice.
      options.storage_read_chunk = 512;
      options.link_write_chunk = 1024;
    }
  }

  ~Impl() {
    alive.reset();
    main_timer.cancel();
    isr_timer.cancel();
    tx_timer.cancel();
    power_timer.cancel();
    rx_retry_timer.cancel();
    storage.power_loss();
    stream->cancel();
  }

  // ---- module clock: tick = start_tick + (t − power-on) × (1 + ppm·1e-6), in µs ----
  std::int64_t local_us(TimePoint t) const {
    const std::int64_t elapsed = (t - power_on_at).count();
    const auto drift = static_cast<std::int64_t>(
        std::llround(static_cast<double>(elapsed) * config.clock_ppm * 1e-6));
    const std::int64_t local_ns = elapsed + drift;
    return local_ns >= 0 ? local_ns / 1000 : -((-local_ns + 999) / 1000);
  }
  std::uint64_t tick64(TimePoint t) const {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(config.start_tick) + local_us(t));
  }
  std::uint32_t tick32(TimePoint t) const { return static_cast<std::uint32_t>(tick64(t)); }

  /// The earliest rig time at which the module clock shows `tick` (the tick nearest after
  /// `ref`'s), `ref` itself if that tick has passed.
  TimePoint time_of_tick(std::uint32_t tick, TimePoint ref) const {
    const auto delta = static_cast<std::int32_t>(tick - tick32(ref));
    if (delta <= 0) return ref;
    const std::uint64_t target = tick64(ref) + static_cast<std::uint64_t>(delta);
    const auto local = static_cast<double>(static_cast<std::int64_t>(target) -
                                           static_cast<std::int64_t>(config.start_tick));
    TimePoint t = power_on_at + Nanos(static_cast<std::int64_t>(
                                    std::ceil(local * 1000.0 / (1.0 + config.clock_ppm * 1e-6))));
    while (tick64(t) < target) t += Nanos(1);
    while (t > ref && tick64(t - Nanos(1)) >= target) t -= Nanos(1);
    return t;
  }

  template <class F>
  auto guarded(F f) {
    return [weak = std::weak_ptr<int>(alive), f](const boost::system::error_code& ec) {
      if (ec || weak.expired()) return;
      f();
    };
  }

  // ---- power ----
  void start() {
    if (powered) return;
    powered = true;
    ++power_index;
    power_on_at = RigClock::now();
    extender = fw::TickExtender(static_cast<std::int64_t>(config.start_tick));
    bno.power_on(power_on_at, power_index);
    module.emplace(hal, options);
    cpu.set(power_on_at);
    main_free_at = power_on_at;
    isr_busy_until = power_on_at;
    module->boot();
    main_free_at = cpu.now();
    schedule_main(main_free_at);
    start_read();
  }

  void power_off() {
    power_timer.cancel();
    if (!powered) return;
    powered = false;
    main_timer.cancel();
    isr_timer.cancel();
    main_pending = false;
    armed = false;
    module.reset();
    storage.power_loss();
    bno.power_off();
    rx_fifo.clear();
    // Frames the firmware had not yet handed to USB die with it.
    while (tx_chunks.size() > (write_in_flight ? 1u : 0u)) {
      tx_pending_bytes -= tx_chunks.back().bytes.size();
      tx_chunks.pop_back();
    }
    tx_blocked = false;
    main_free_at = isr_busy_until = RigClock::now();
  }

  void power_cycle(RigClock::duration off) {
    power_off();
    if (off <= RigClock::duration::zero()) {
      start();
      return;
    }
    power_timer.expires_after(off);
    power_timer.async_wait(guarded([this] { start(); }));
  }

  // ---- the two firmware contexts ----
  void schedule_main(TimePoint at) {
    if (!powered) return;
    at = std::max({at, main_free_at, isr_busy_until, RigClock::now()});
    if (main_pending && main_at <= at) return;
    main_pending = true;
    main_at = at;
    main_timer.expires_at(at);
    main_timer.async_wait(guarded([this] { run_main(); }));
  }

  void run_main() {
    main_pending = false;
    if (!powered) return;
    const TimePoint now = RigClock::now();
    if (now < main_free_at || now < isr_busy_until) {
      schedule_main(now);
      return;
    }
    cpu.set(now);
    const fw::PollHint h = module->poll();
    cpu.charge(config.costs.poll_overhead);
    main_free_at = cpu.now();
    ++main_slices;
    if (h.more_work && !tx_blocked) {
      schedule_main(main_free_at);
    } else if (h.has_wake) {
      schedule_main(time_of_tick(h.wake_tick, main_free_at));
    }
  }

  void arm(std::uint32_t tick) {
    armed = true;
    if (config.sampling == SamplingContext::kMainLoop) return;  // poll() samples
    isr_timer.expires_at(time_of_tick(tick, cpu.now()));
    isr_timer.async_wait(guarded([this] { run_isr(); }));
  }

  void disarm() {
    armed = false;
    isr_timer.cancel();
  }

  void run_isr() {
    if (!powered || !armed) return;
    const TimePoint now = RigClock::now();
    if (now < isr_busy_until) {  // the previous interrupt still runs
      isr_timer.expires_at(isr_busy_until);
      isr_timer.async_wait(guarded([this] { run_isr(); }));
      return;
    }
    armed = false;  // one-shot: service() re-arms
    cpu.set(now);
    module->on_sample_timer();
    cpu.charge(config.costs.poll_overhead);  // interrupt entry and exit
    const TimePoint end = cpu.now();
    isr_busy_until = end;
    // The interrupt preempted the main context: what it was doing ends that much later.
    if (main_free_at > now) main_free_at += end - now;
    // Wake the main context only for work the samples made (a sealed block, stream records);
    // its own deadlines (stream flush, sync) are in its last poll hint.
    if (module->main_work_pending()) schedule_main(end);
  }

  // ---- link ----
  void start_read() {
    if (reading || !stream->is_open()) return;
    reading = true;
    stream->async_read_some(
        rx_buf, [weak = std::weak_ptr<int>(alive), this](const std::error_code& ec, std::size_t n) {
          if (weak.expired()) return;
          reading = false;
          if (!ec) {
            if (powered) {
              rx_fifo.insert(rx_fifo.end(), rx_buf.begin(),
                             rx_buf.begin() + static_cast<std::ptrdiff_t>(n));
              schedule_main(RigClock::now());
            }
            start_read();
            return;
          }
          if (!stream->is_open()) return;  // closed for good
          // Link down (USB gone) or aborted: try again a little later.
          rx_retry_timer.expires_after(kLinkRetry);
          rx_retry_timer.async_wait(guarded([this] { start_read(); }));
        });
  }

  std::size_t link_read(std::span<std::uint8_t> out) {
    const std::size_t n = std::min(out.size(), rx_fifo.size());
    std::copy_n(rx_fifo.begin(), n, out.begin());
    rx_fifo.erase(rx_fifo.begin(), rx_fifo.begin() + static_cast<std::ptrdiff_t>(n));
    cpu.charge(config.costs.decode_per_byte * static_cast<std::int64_t>(n));
    return n;
  }

  std::size_t link_write(std::span<const std::uint8_t> data) {
    const std::size_t room = kTxWindow > tx_pending_bytes ? kTxWindow - tx_pending_bytes : 0;
    const std::size_t n = std::min(room, data.size());
    if (n < data.size()) tx_blocked = true;
    if (n == 0) return 0;
    const auto per_byte = config.costs.usb_write_per_byte + config.costs.encode_per_byte;
    cpu.charge(config.costs.usb_write_fixed + per_byte * static_cast<std::int64_t>(n));
    tx_chunks.push_back(
        TxChunk{cpu.now(), std::vector<std::uint8_t>(data.begin(), data.begin() + n)});
    tx_pending_bytes += n;
    ++link_writes;
    pump();
    return n;
  }

  void pump() {
    if (write_in_flight || tx_chunks.empty()) return;
    const TimePoint now = RigClock::now();
    if (tx_chunks.front().release > now) {
      tx_timer.expires_at(tx_chunks.front().release);
      tx_timer.async_wait(guarded([this] { pump(); }));
      return;
    }
    write_in_flight = true;
    stream->async_write(tx_chunks.front().bytes, [weak = std::weak_ptr<int>(alive), this](
                                                     const std::error_code&, std::size_t) {
      if (weak.expired()) return;
      // Written or lost with the link: either way it has left the module.
      write_in_flight = false;
      tx_pending_bytes -= tx_chunks.front().bytes.size();
      tx_chunks.pop_front();
      if (tx_blocked) {
        tx_blocked = false;
        schedule_main(RigClock::now());
      }
      pump();
    });
  }

  // ---- observation ----
  void on_sample(std::uint32_t slot, std::uint32_t read) {
    const std::int64_t slot64 = extender.extend(slot);
    const std::int64_t read64 = slot64 + static_cast<std::int32_t>(read - slot);
    log.push_back(
        SampleTiming{static_cast<std::uint64_t>(slot64), static_cast<std::uint64_t>(read64)});
    ++stats.imu_samples;
    const std::int64_t late = read64 - slot64;
    stats.max_lateness_us = std::max(stats.max_lateness_us, late);
    if (late > 1000) ++stats.late_over_1ms;
  }

  /// Runs `f` on the firmware with the CPU cursor at rig time now (accessors between slices).
  template <class F>
  auto at_now(F f) {
    const TimePoint saved = cpu.now();
    cpu.set(std::max(saved, RigClock::now()));
    auto r = f();
    cpu.set(saved);
    return r;
  }

  rig::EventLoop& loop;
  std::unique_ptr<rig::ByteStream> stream;
  SimulatedModuleConfig config;
  TurntableWorld world;
  SimCpu cpu;
  SimulatedBno055 bno;
  SimulatedStorage storage;
  ClockHal clock_hal;
  TimerHal timer_hal;
  LinkHal link_hal;
  TraceHal trace_hal;
  fw::hal::Hal hal;
  fw::ModuleOptions options;
  std::optional<fw::Module> module;

  std::shared_ptr<int> alive = std::make_shared<int>(0);
  bool powered = false;
  std::uint64_t power_index = 0;
  TimePoint power_on_at{};
  TimePoint main_free_at{};
  TimePoint isr_busy_until{};
  bool main_pending = false;
  TimePoint main_at{};
  rig::Timer main_timer;
  rig::Timer isr_timer;
  rig::Timer tx_timer;
  rig::Timer power_timer;
  rig::Timer rx_retry_timer;
  bool armed = false;
  int lock_depth = 0;

  std::array<std::uint8_t, 4096> rx_buf{};
  std::deque<std::uint8_t> rx_fifo;
  bool reading = false;
  std::deque<TxChunk> tx_chunks;
  std::size_t tx_pending_bytes = 0;
  bool write_in_flight = false;
  bool tx_blocked = false;

  fw::TickExtender extender{};
  std::vector<SampleTiming> log;
  SamplingStats stats;
  std::uint64_t main_slices = 0;
  std::uint64_t link_writes = 0;
};

SimulatedModule::SimulatedModule(rig::EventLoop& loop, std::unique_ptr<rig::ByteStream> device_end,
                                 SimulatedModuleConfig config)
    : impl_(std::make_unique<Impl>(loop, std::move(device_end), std::move(config))) {}

SimulatedModule::~SimulatedModule() = default;

void SimulatedModule::start() {
  impl_->start();
}
void SimulatedModule::power_off() {
  impl_->power_off();
}
void SimulatedModule::power_cycle(rig::RigClock::duration off_time) {
  impl_->power_cycle(off_time);
}
bool SimulatedModule::powered() const {
  return impl_->powered;
}

bool SimulatedModule::ready() const {
  return impl_->powered && impl_->module.has_value() && impl_->module->ready();
}

void SimulatedModule::inject_storage_spike(rig::RigClock::duration duration) {
  impl_->storage.inject_spike(duration);
}
void SimulatedModule::set_storage_full(bool full) {
  impl_->storage.set_full(full);
}
void SimulatedModule::set_sensor_responding(bool responding) {
  impl_->bno.set_responding(responding);
}

std::uint64_t SimulatedModule::module_time_us() const {
  return impl_->powered ? impl_->tick64(RigClock::now()) : 0;
}

double SimulatedModule::world_time_s_of_module_ns(std::int64_t module_ns) const {
  const double local_ns =
      static_cast<double>(module_ns) - static_cast<double>(impl_->config.start_tick) * 1000.0;
  return rig::seconds_since_start(impl_->power_on_at) +
         local_ns * 1e-9 / (1.0 + impl_->config.clock_ppm * 1e-6);
}

fw::StatusResponse SimulatedModule::status() const {
  if (!impl_->module) return {};
  return impl_->at_now([this] { return impl_->module->status(); });
}

const std::vector<SampleTiming>& SimulatedModule::imu_sample_log() const {
  return impl_->log;
}
void SimulatedModule::clear_sample_log() {
  impl_->log.clear();
  impl_->stats = SamplingStats{};
}

SamplingStats SimulatedModule::sampling_stats() const {
  SamplingStats s = impl_->stats;
  if (impl_->module) {
    s.mag_reads = impl_->module->sampler_counters().mag_reads.load(std::memory_order_relaxed);
  }
  return s;
}

StorageStats SimulatedModule::storage_stats() const {
  return impl_->storage.stats();
}

const SimulatedModuleConfig& SimulatedModule::config() const {
  return impl_->config;
}

}  // namespace imurig::sim
