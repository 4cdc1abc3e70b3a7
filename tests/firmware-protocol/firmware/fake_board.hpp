// A fake board for the firmware core (firmware-protocol/firmware/): a settable µs clock, a timer
// whose interrupt the test fires at the armed tick, a BNO055-like register file that logs every
// transfer, storage in memory with durability, and a link of byte queues. No costs: the clock
// moves only when the test (or a delay) moves it.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "firmware-protocol/firmware/bno055_registers.hpp"
#include "firmware-protocol/firmware/module.hpp"
#include "firmware-protocol/frame_decoder.hpp"
#include "firmware-protocol/message_codec.hpp"
#include "tests/firmware-protocol/proto_test_util.hpp"

namespace imurig::fw::test {

struct FakeClock final : hal::Clock {
  std::uint32_t now = 0;
  std::uint32_t now_us() override { return now; }
  void delay_us(std::uint32_t us) override { now += us; }
};

struct FakeTimer final : hal::SampleTimer {
  bool armed = false;
  std::uint32_t tick = 0;
  int depth = 0;
  void arm(std::uint32_t t) override {
    armed = true;
    tick = t;
  }
  void disarm() override { armed = false; }
  void lock() override { ++depth; }
  void unlock() override { --depth; }
};

struct Transfer {
  bool write = false;
  std::uint8_t page = 0;
  std::uint8_t reg = 0;
  std::vector<std::uint8_t> bytes;
  std::uint32_t time = 0;
};

/// Register file with the BNO055's page switch; data registers hold whatever the test puts
/// there. Answers nothing before `ready_at` or while `responding` is false.
struct FakeBno final : hal::RegisterBus {
  explicit FakeBno(FakeClock& c) : clock(c) {
    page0[0x00] = 0xA0;
    page0[0x01] = 0xFB;
    page0[0x02] = 0x32;
    page0[0x03] = 0x0F;
  }
  hal::Status read(std::uint8_t reg, std::span<std::uint8_t> out) override {
    if (!answers()) return hal::Status::kNack;
    log.push_back({false, page, reg, {}, clock.now});
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = regs()[static_cast<std::uint8_t>(reg + i)];
    log.back().bytes.assign(out.begin(), out.end());
    if (page == 0 && reg <= bno055reg::kRegMagData && reg + out.size() > bno055reg::kRegMagData) {
      ++mag_reads;
    }
    return hal::Status::kOk;
  }
  hal::Status write(std::uint8_t reg, std::span<const std::uint8_t> data) override {
    if (!answers()) return hal::Status::kNack;
    log.push_back({true, page, reg, {data.begin(), data.end()}, clock.now});
    for (std::size_t i = 0; i < data.size(); ++i) {
      const auto r = static_cast<std::uint8_t>(reg + i);
      if (r == bno055reg::kRegPageId) {
        page = data[i];
      } else if (page == 1 && ignore_config_writes) {
        continue;  // a chip that does not take its configuration
      } else {
        regs()[r] = data[i];
      }
    }
    return hal::Status::kOk;
  }
  bool answers() const {
    return responding && static_cast<std::int32_t>(clock.now - ready_at) >= 0;
  }
  std::array<std::uint8_t, 256>& regs() { return page == 0 ? page0 : page1; }
  void set_triad(std::uint8_t reg, std::int16_t x, std::int16_t y, std::int16_t z) {
    for (std::int16_t v : {x, y, z}) {
      page0[reg++] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) & 0xFF);
      page0[reg++] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8);
    }
  }
  std::vector<Transfer> writes() const {
    std::vector<Transfer> w;
    for (const auto& t : log) {
      if (t.write) w.push_back(t);
    }
    return w;
  }

  FakeClock& clock;
  std::array<std::uint8_t, 256> page0{};
  std::array<std::uint8_t, 256> page1{};
  std::uint8_t page = 0;
  bool responding = true;
  bool ignore_config_writes = false;
  std::uint32_t ready_at = 0;
  std::vector<Transfer> log;
  int mag_reads = 0;
};

/// Files in memory; a file open for writing is durable up to its last sync.
struct MemStorage final : hal::Storage {
  bool mounted() override { return true; }
  std::uint64_t capacity_bytes() override { return capacity; }
  std::uint64_t free_bytes() override {
    std::uint64_t used = 0;
    for (const auto& [n, f] : files) used += f.size();
    return full || used >= capacity ? 0 : capacity - used;
  }
  hal::Status create(std::string_view name) override {
    if (!open.empty()) return hal::Status::kBusy;
    if (files.count(std::string(name))) return hal::Status::kExists;
    if (full) return hal::Status::kNoSpace;
    open = std::string(name);
    files[open] = {};
    durable = 0;
    return hal::Status::kOk;
  }
  hal::Status append(std::span<const std::uint8_t> data) override {
    if (open.empty()) return hal::Status::kIoError;
    if (full) return hal::Status::kNoSpace;
    auto& f = files[open];
    f.insert(f.end(), data.begin(), data.end());
    ++appends;
    return hal::Status::kOk;
  }
  hal::Status sync() override {
    if (open.empty()) return hal::Status::kIoError;
    durable = files[open].size();
    ++syncs;
    return hal::Status::kOk;
  }
  hal::Status close() override {
    if (open.empty()) return hal::Status::kIoError;
    open.clear();
    return hal::Status::kOk;
  }
  hal::Status read(std::string_view name, std::uint32_t offset, std::span<std::uint8_t> out,
                   std::size_t& got) override {
    got = 0;
    const auto it = files.find(std::string(name));
    if (it == files.end()) return hal::Status::kNotFound;
    if (offset < it->second.size()) {
      got = std::min<std::size_t>(out.size(), it->second.size() - offset);
      std::copy_n(it->second.begin() + offset, got, out.begin());
    }
    return hal::Status::kOk;
  }
  hal::Status file_size(std::string_view name, std::uint32_t& size) override {
    const auto it = files.find(std::string(name));
    if (it == files.end()) return hal::Status::kNotFound;
    size = static_cast<std::uint32_t>(it->second.size());
    return hal::Status::kOk;
  }
  hal::Status remove(std::string_view name) override {
    return files.erase(std::string(name)) ? hal::Status::kOk : hal::Status::kNotFound;
  }
  hal::Status list(std::uint16_t index, hal::FileName& name, std::uint32_t& size) override {
    if (index >= files.size()) return hal::Status::kNotFound;
    auto it = files.begin();
    std::advance(it, index);
    name.assign(it->first);
    size = static_cast<std::uint32_t>(it->second.size());
    return hal::Status::kOk;
  }
  /// Power loss: the open file is cut back to its last sync.
  void power_loss() {
    if (open.empty()) return;
    files[open].resize(durable);
    open.clear();
  }

  std::map<std::string, std::vector<std::uint8_t>> files;
  std::string open;
  std::size_t durable = 0;
  std::uint64_t capacity = 64ull << 20;
  bool full = false;
  int appends = 0;
  int syncs = 0;
};

struct FakeLink final : hal::SerialLink {
  std::size_t read(std::span<std::uint8_t> out) override {
    const std::size_t n = std::min(out.size(), rx.size());
    std::copy_n(rx.begin(), n, out.begin());
    rx.erase(rx.begin(), rx.begin() + static_cast<std::ptrdiff_t>(n));
    return n;
  }
  std::size_t write(std::span<const std::uint8_t> data) override {
    ++writes;
    tx.insert(tx.end(), data.begin(), data.end());
    return data.size();
  }
  std::deque<std::uint8_t> rx;
  std::vector<std::uint8_t> tx;
  int writes = 0;
};

/// The board: runs the core in steps of `step_us`, firing the sample interrupt at its tick.
class FakeBoard {
 public:
  explicit FakeBoard(std::uint32_t start_tick = 0, ModuleOptions options = {}) : bno(clock) {
    clock.now = start_tick;
    bno.ready_at = start_tick;
    module.emplace(hal, options);
  }

  void boot() { module->boot(); }

  void run_for(std::uint32_t us, std::uint32_t step_us = 100) {
    const std::uint32_t end = clock.now + us;
    while (static_cast<std::int32_t>(end - clock.now) > 0) {
      clock.now += step_us;
      if (timer.armed && static_cast<std::int32_t>(clock.now - timer.tick) >= 0 &&
          !block_interrupt) {
        timer.armed = false;
        module->on_sample_timer();
      }
      module->poll();
      collect();
    }
  }

  template <class M>
  void send(const M& msg, std::uint16_t id) {
    std::vector<std::uint8_t> f(max_encoded_frame_size(M::kMaxPayloadSize));
    f.resize(encode_message(msg, id, f));
    link.rx.insert(link.rx.end(), f.begin(), f.end());
  }

  /// Sends and runs until a frame with that id came (at most `us`).
  template <class Resp, class Req>
  std::optional<Resp> call(const Req& req, std::uint16_t id, std::uint32_t us = 200'000) {
    send(req, id);
    for (std::uint32_t t = 0; t < us; t += 1000) {
      run_for(1000);
      for (auto it = frames.begin(); it != frames.end(); ++it) {
        if (it->header.request_id != id) continue;
        last = *it;
        frames.erase(it);
        Resp r;
        if (decode_message(last->view(), r) != DecodeStatus::kOk) return std::nullopt;
        return r;
      }
    }
    return std::nullopt;
  }

  std::optional<ErrorResponse> error_of_last() const {
    ErrorResponse e;
    if (last && decode_message(last->view(), e) == DecodeStatus::kOk) return e;
    return std::nullopt;
  }

  /// Power loss and restart of the module (storage keeps what was synced).
  void reset(ModuleOptions options = {}) {
    storage.power_loss();
    module.reset();
    timer.armed = false;
    link.rx.clear();
    module.emplace(hal, options);
    module->boot();
  }

  FakeClock clock;
  FakeTimer timer;
  FakeBno bno;
  MemStorage storage;
  FakeLink link;
  hal::Hal hal{clock, timer, bno, storage, link, nullptr};
  std::optional<Module> module;
  std::vector<ReceivedFrame> frames;
  std::optional<ReceivedFrame> last;
  bool block_interrupt = false;

 private:
  void collect() {
    std::span<const std::uint8_t> bytes(link.tx);
    while (!bytes.empty()) {
      const auto r = decoder_->feed(bytes);
      bytes = bytes.subspan(r.consumed);
      if (r.status == FrameStatus::kFrame) {
        const FrameView& v = decoder_->frame();
        frames.push_back({v.header, {v.payload.begin(), v.payload.end()}});
      }
    }
    link.tx.clear();
  }
  StaticFrameDecoder<> decoder_;
};

}  // namespace imurig::fw::test
