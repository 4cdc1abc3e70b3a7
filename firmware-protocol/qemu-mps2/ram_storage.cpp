#include "firmware-protocol/qemu-mps2/ram_storage.hpp"

#include <cstring>

namespace imurig::mps2 {

using fw::hal::Status;

RamStorage::RamStorage(std::span<std::uint8_t> disk) : disk_(disk) {
  const std::size_t n = disk.size() / kClusterSize;
  clusters_ = static_cast<std::uint16_t>(n < kMaxClusters ? n : kMaxClusters);
  free_clusters_ = clusters_;
  next_.fill(kFree);
}

int RamStorage::find(std::string_view name) const {
  for (std::size_t i = 0; i < files_.size(); ++i) {
    if (files_[i].used && files_[i].name.view() == name) return static_cast<int>(i);
  }
  return -1;
}

std::uint16_t RamStorage::allocate() {
  for (std::uint16_t k = 0; k < clusters_; ++k) {
    const auto c = static_cast<std::uint16_t>((alloc_hint_ + k) % clusters_);
    if (next_[c] == kFree) {
      next_[c] = kEnd;
      alloc_hint_ = static_cast<std::uint16_t>((c + 1) % clusters_);
      --free_clusters_;
      return c;
    }
  }
  return kEnd;
}

Status RamStorage::create(std::string_view name) {
  if (writing_ >= 0) return Status::kBusy;
  if (name.empty() || name.size() > fw::hal::kMaxFileNameLength) return Status::kIoError;
  if (find(name) >= 0) return Status::kExists;
  for (std::size_t i = 0; i < files_.size(); ++i) {
    if (files_[i].used) continue;
    files_[i] = Entry{};
    files_[i].used = true;
    files_[i].name.assign(name);
    writing_ = static_cast<int>(i);
    return Status::kOk;
  }
  return Status::kNoSpace;  // directory full
}

Status RamStorage::append(std::span<const std::uint8_t> data) {
  if (writing_ < 0) return Status::kIoError;
  Entry& e = files_[static_cast<std::size_t>(writing_)];
  std::size_t done = 0;
  while (done < data.size()) {
    const std::size_t in_cluster = e.size % kClusterSize;
    if (in_cluster == 0) {  // the last cluster is full (or there is none yet)
      const std::uint16_t c = allocate();
      if (c == kEnd) return Status::kNoSpace;
      if (e.first == kEnd) {
        e.first = c;
      } else {
        next_[e.last] = c;
      }
      e.last = c;
    }
    const std::size_t n = data.size() - done < kClusterSize - in_cluster
                              ? data.size() - done
                              : kClusterSize - in_cluster;
    std::memcpy(cluster(e.last) + in_cluster, data.data() + done, n);
    done += n;
    e.size += static_cast<std::uint32_t>(n);
  }
  return Status::kOk;
}

Status RamStorage::sync() {
  return writing_ >= 0 ? Status::kOk : Status::kIoError;
}

Status RamStorage::close() {
  if (writing_ < 0) return Status::kIoError;
  writing_ = -1;
  return Status::kOk;
}

Status RamStorage::read(std::string_view name, std::uint32_t offset, std::span<std::uint8_t> out,
                        std::size_t& got) {
  got = 0;
  const int i = find(name);
  if (i < 0) return Status::kNotFound;
  const Entry& e = files_[static_cast<std::size_t>(i)];
  if (offset >= e.size) return Status::kOk;
  std::uint16_t c = e.first;
  for (std::uint32_t skip = offset / kClusterSize; skip > 0; --skip) c = next_[c];
  std::uint32_t pos = offset;
  while (got < out.size() && pos < e.size && c < clusters_) {
    const std::size_t in_cluster = pos % kClusterSize;
    std::size_t n = kClusterSize - in_cluster;
    if (n > out.size() - got) n = out.size() - got;
    if (n > e.size - pos) n = e.size - pos;
    std::memcpy(out.data() + got, cluster(c) + in_cluster, n);
    got += n;
    pos += static_cast<std::uint32_t>(n);
    if (pos % kClusterSize == 0) c = next_[c];
  }
  return Status::kOk;
}

Status RamStorage::file_size(std::string_view name, std::uint32_t& size) {
  const int i = find(name);
  if (i < 0) return Status::kNotFound;
  size = files_[static_cast<std::size_t>(i)].size;
  return Status::kOk;
}

Status RamStorage::remove(std::string_view name) {
  const int i = find(name);
  if (i < 0) return Status::kNotFound;
  Entry& e = files_[static_cast<std::size_t>(i)];
  for (std::uint16_t c = e.first; c != kEnd && c < clusters_;) {
    const std::uint16_t n = next_[c];
    next_[c] = kFree;
    ++free_clusters_;
    c = n;
  }
  if (writing_ == i) writing_ = -1;
  e = Entry{};
  return Status::kOk;
}

Status RamStorage::list(std::uint16_t index, fw::hal::FileName& name, std::uint32_t& size) {
  std::uint16_t k = 0;
  for (const Entry& e : files_) {
    if (!e.used) continue;
    if (k++ == index) {
      name = e.name;
      size = e.size;
      return Status::kOk;
    }
  }
  return Status::kNotFound;
}

}  // namespace imurig::mps2
