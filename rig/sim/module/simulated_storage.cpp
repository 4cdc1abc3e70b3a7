#include "rig/sim/module/simulated_storage.hpp"
#include "rig/common/random.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "rig/sim/module/sd_card_dir.hpp"

namespace imurig::sim {
namespace {

using fw::hal::Status;
constexpr std::uint64_t kSector = 512;

std::uint64_t sectors(std::uint64_t bytes) {
  return (bytes + kSector - 1) / kSector;
}

}  // namespace

SimulatedStorage::SimulatedStorage(SimCpu& cpu, std::filesystem::path dir,
                                   std::uint64_t capacity_bytes, const ModuleCosts& costs,
                                   std::uint64_t seed)
    : cpu_(cpu), dir_(std::move(dir)), capacity_(capacity_bytes), costs_(costs), rng_(seed) {
  if (dir_.empty()) {
    throw std::invalid_argument("SimulatedModuleConfig.storage_dir must name a directory");
  }
  // Only a new or empty directory, or one that is already a card, is used (sd_card_dir.hpp).
  claim_sd_card_dir(dir_, "SimulatedModuleConfig.storage_dir");
}

bool SimulatedStorage::valid_name(std::string_view name) {
  if (name.empty() || name.size() > fw::hal::kMaxFileNameLength) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
  });
}

std::filesystem::path SimulatedStorage::path_of(std::string_view name) const {
  return dir_ / std::string(name);
}

std::uint64_t SimulatedStorage::used_bytes() {
  if (!used_known_) {
    used_ = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir_)) {
      if (e.is_regular_file() && e.path().filename() != std::string(kSdCardMarker)) {
        used_ += sectors(e.file_size()) * kSector;
      }
    }
    used_known_ = true;
  }
  return used_;
}

std::uint64_t SimulatedStorage::free_bytes() {
  if (full_) return 0;
  const std::uint64_t used = used_bytes();
  return used >= capacity_ ? 0 : capacity_ - used;
}

Status SimulatedStorage::create(std::string_view name) {
  cpu_.charge(costs_.storage_open);
  if (!valid_name(name)) return Status::kIoError;
  if (!open_name_.empty()) return Status::kBusy;
  const std::filesystem::path p = path_of(name);
  if (std::filesystem::exists(p)) return Status::kExists;
  if (full_ || used_bytes() + kSector > capacity_) {
    ++stats_.failed_writes;
    return Status::kNoSpace;
  }
  open_file_.open(p, std::ios::binary | std::ios::out | std::ios::trunc);
  if (!open_file_) return Status::kIoError;
  open_name_ = std::string(name);
  open_size_ = 0;
  durable_size_ = 0;
  return Status::kOk;
}

Status SimulatedStorage::append(std::span<const std::uint8_t> data) {
  if (open_name_.empty()) return Status::kIoError;
  std::chrono::nanoseconds cost =
      costs_.storage_block_write * static_cast<std::int64_t>(sectors(data.size()));
  if (injected_spike_.count() > 0) {
    cost += injected_spike_;
    injected_spike_ = std::chrono::nanoseconds(0);
    ++stats_.spikes;
  } else if (costs_.storage_spike_probability > 0.0 &&
             uniform01(rng_) < costs_.storage_spike_probability) {
    cost += std::chrono::nanoseconds(static_cast<std::int64_t>(
        uniform01(rng_) * static_cast<double>(costs_.storage_spike_max.count())));
    ++stats_.spikes;
  }
  cpu_.charge(cost);
  // A new cluster (here: sector) is allocated when the file grows past its last one.
  const std::uint64_t growth = sectors(open_size_ + data.size()) - sectors(open_size_);
  if (full_ || (growth > 0 && used_bytes() + growth * kSector > capacity_)) {
    ++stats_.failed_writes;
    return Status::kNoSpace;
  }
  open_file_.write(reinterpret_cast<const char*>(data.data()),
                   static_cast<std::streamsize>(data.size()));
  if (!open_file_) return Status::kIoError;
  used_bytes();
  used_ += growth * kSector;
  open_size_ += data.size();
  stats_.blocks_written += sectors(data.size());
  return Status::kOk;
}

Status SimulatedStorage::sync() {
  cpu_.charge(costs_.storage_sync);
  if (open_name_.empty()) return Status::kIoError;
  open_file_.flush();
  durable_size_ = open_size_;
  ++stats_.syncs;
  return Status::kOk;
}

Status SimulatedStorage::close() {
  if (open_name_.empty()) return Status::kIoError;
  const Status s = sync();
  open_file_.close();
  open_name_.clear();
  return s;
}

void SimulatedStorage::power_loss() {
  if (open_name_.empty()) return;
  open_file_.close();
  std::error_code ec;
  std::filesystem::resize_file(path_of(open_name_), durable_size_, ec);
  open_name_.clear();
  used_known_ = false;
}

Status SimulatedStorage::read(std::string_view name, std::uint32_t offset,
                              std::span<std::uint8_t> out, std::size_t& got) {
  got = 0;
  if (!valid_name(name)) return Status::kNotFound;
  if (name == open_name_) open_file_.flush();
  std::ifstream in(path_of(name), std::ios::binary);
  if (!in) {
    cpu_.charge(costs_.storage_block_read);
    return Status::kNotFound;
  }
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  if (offset < size) {
    const std::uint64_t n = std::min<std::uint64_t>(out.size(), size - offset);
    in.seekg(static_cast<std::streamoff>(offset));
    in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n));
    got = static_cast<std::size_t>(in.gcount());
  }
  const std::uint64_t blocks = std::max<std::uint64_t>(1, sectors(got));
  cpu_.charge(costs_.storage_block_read * static_cast<std::int64_t>(blocks));
  stats_.blocks_read += sectors(got);
  return got == 0 && offset < size ? Status::kIoError : Status::kOk;
}

Status SimulatedStorage::file_size(std::string_view name, std::uint32_t& size) {
  cpu_.charge(costs_.storage_block_read);
  std::error_code ec;
  if (!valid_name(name)) return Status::kNotFound;
  const auto s = std::filesystem::file_size(path_of(name), ec);
  if (ec) return Status::kNotFound;
  size = static_cast<std::uint32_t>(s);
  return Status::kOk;
}

Status SimulatedStorage::remove(std::string_view name) {
  cpu_.charge(costs_.storage_block_write);
  // The card removes only files it names itself: nothing else in the directory is ever removed.
  if (!valid_name(name) || !is_card_file_name(name)) return Status::kNotFound;
  if (name == open_name_) return Status::kBusy;
  std::error_code ec;
  used_known_ = false;
  return std::filesystem::remove(path_of(name), ec) ? Status::kOk : Status::kNotFound;
}

Status SimulatedStorage::list(std::uint16_t index, fw::hal::FileName& name, std::uint32_t& size) {
  cpu_.charge(costs_.storage_block_read);
  std::vector<std::pair<std::string, std::uint64_t>> files;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) {
    if (!e.is_regular_file()) continue;
    const std::string n = e.path().filename().string();
    if (valid_name(n)) files.emplace_back(n, e.file_size());
  }
  std::sort(files.begin(), files.end());
  if (index >= files.size()) return Status::kNotFound;
  name.assign(files[index].first);
  size = static_cast<std::uint32_t>(files[index].second);
  return Status::kOk;
}

StorageStats SimulatedStorage::stats() {
  StorageStats s = stats_;
  s.used_bytes = used_bytes();
  return s;
}

}  // namespace imurig::sim
