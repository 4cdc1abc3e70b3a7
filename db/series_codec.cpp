#include "db/series_codec.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <stdexcept>
#include <string_view>

namespace imurig::db {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the series codec writes doubles with memcpy: a big-endian host needs byte swaps");

constexpr std::string_view kTruthMagic = "IMTS";
constexpr std::string_view kEstimateMagic = "IMES";
constexpr std::uint16_t kTruthHasBias = 1;

class Writer {
 public:
  explicit Writer(std::size_t reserve) { out_.reserve(reserve); }

  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    out_.insert(out_.end(), p, p + size);
  }
  template <class T>
  void scalar(T value) {
    bytes(&value, sizeof value);
  }
  void varint(std::uint64_t v) {
    while (v >= 0x80) {
      out_.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    out_.push_back(static_cast<std::uint8_t>(v));
  }
  void times(std::span<const std::int64_t> t) {
    std::int64_t previous = 0;
    for (const std::int64_t ti : t) {
      // Wrapping subtraction in unsigned arithmetic: defined for any pair of int64 values.
      const auto delta = static_cast<std::int64_t>(static_cast<std::uint64_t>(ti) -
                                                   static_cast<std::uint64_t>(previous));
      varint((static_cast<std::uint64_t>(delta) << 1) ^ static_cast<std::uint64_t>(delta >> 63));
      previous = ti;
    }
  }
  void bits(const std::vector<bool>& flags) {
    std::vector<std::uint8_t> packed((flags.size() + 7) / 8, 0);
    for (std::size_t i = 0; i < flags.size(); ++i) {
      if (flags[i]) packed[i / 8] = static_cast<std::uint8_t>(packed[i / 8] | (1u << (i % 8)));
    }
    bytes(packed.data(), packed.size());
  }
  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  std::vector<std::uint8_t> out_;
};

class Reader {
 public:
  Reader(std::span<const std::uint8_t> blob, std::string_view what) : blob_(blob), what_(what) {}

  void need(std::size_t size, std::string_view field) const {
    if (blob_.size() - pos_ < size) {
      throw std::invalid_argument(
          fmt::format("{} blob: truncated in '{}' at byte {} (needs {} more bytes, {} left)", what_,
                      field, pos_, size, blob_.size() - pos_));
    }
  }
  void bytes(void* out, std::size_t size, std::string_view field) {
    need(size, field);
    std::memcpy(out, blob_.data() + pos_, size);
    pos_ += size;
  }
  template <class T>
  T scalar(std::string_view field) {
    T v{};
    bytes(&v, sizeof v, field);
    return v;
  }
  std::uint64_t varint(std::string_view field) {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      need(1, field);
      const std::uint8_t b = blob_[pos_++];
      v |= std::uint64_t{b & 0x7Fu} << shift;
      if ((b & 0x80u) == 0) return v;
    }
    throw std::invalid_argument(
        fmt::format("{} blob: varint longer than 10 bytes in '{}' at byte {}", what_, field, pos_));
  }
  std::vector<std::int64_t> times(std::size_t n) {
    std::vector<std::int64_t> t(n);
    std::uint64_t previous = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t z = varint("t_ns");
      const std::uint64_t delta = (z >> 1) ^ (~(z & 1) + 1);  // zigzag decode
      previous += delta;
      t[i] = static_cast<std::int64_t>(previous);
    }
    return t;
  }
  std::vector<double> doubles(std::size_t n, std::string_view field) {
    std::vector<double> v(n);
    if (n > 0) bytes(v.data(), n * sizeof(double), field);
    return v;
  }
  std::vector<bool> bits(std::size_t n, std::string_view field) {
    const std::size_t size = (n + 7) / 8;
    need(size, field);
    std::vector<bool> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = ((blob_[pos_ + i / 8] >> (i % 8)) & 1u) != 0;
    pos_ += size;
    return out;
  }
  std::uint16_t header(std::string_view magic, std::uint32_t& count) {
    need(12, "header");
    if (std::memcmp(blob_.data(), magic.data(), 4) != 0) {
      throw std::invalid_argument(fmt::format("{} blob: bad magic (expected '{}')", what_, magic));
    }
    pos_ = 4;
    const auto version = scalar<std::uint16_t>("version");
    if (version != kSeriesEncodingVersion) {
      throw std::invalid_argument(
          fmt::format("{} blob: encoding version {} unknown (this program reads {})", what_,
                      version, kSeriesEncodingVersion));
    }
    const auto flags = scalar<std::uint16_t>("flags");
    count = scalar<std::uint32_t>("count");
    return flags;
  }
  void finish() const {
    if (pos_ != blob_.size()) {
      throw std::invalid_argument(fmt::format("{} blob: {} trailing bytes after the last column",
                                              what_, blob_.size() - pos_));
    }
  }

 private:
  std::span<const std::uint8_t> blob_;
  std::string_view what_;
  std::size_t pos_ = 0;
};

std::uint32_t checked_count(std::size_t n, std::string_view what) {
  if (n > 0xFFFFFFFFu) {
    throw std::invalid_argument(fmt::format("{}: {} samples exceed the u32 count", what, n));
  }
  return static_cast<std::uint32_t>(n);
}

template <class Sample, class Get>
void write_column(Writer& w, std::span<const Sample> s, Get get) {
  for (const Sample& x : s) w.scalar(get(x));
}

}  // namespace

std::vector<std::uint8_t> encode_truth_series(std::span<const est::TruthSample> series) {
  const std::uint32_t n = checked_count(series.size(), "truth series");
  bool any_bias = false;
  for (const auto& s : series) any_bias = any_bias || s.gyro_bias_rad_s.has_value();

  Writer w(12 + series.size() * (any_bias ? 69 : 45));
  w.bytes(kTruthMagic.data(), 4);
  w.scalar(kSeriesEncodingVersion);
  w.scalar(static_cast<std::uint16_t>(any_bias ? kTruthHasBias : 0));
  w.scalar(n);
  std::vector<std::int64_t> t;
  t.reserve(series.size());
  for (const auto& s : series) t.push_back(s.t_ns);
  w.times(t);
  write_column(w, series, [](const est::TruthSample& s) { return s.q_wb.w(); });
  write_column(w, series, [](const est::TruthSample& s) { return s.q_wb.x(); });
  write_column(w, series, [](const est::TruthSample& s) { return s.q_wb.y(); });
  write_column(w, series, [](const est::TruthSample& s) { return s.q_wb.z(); });
  write_column(w, series, [](const est::TruthSample& s) { return s.table_rate_rad_s; });
  std::vector<bool> motion;
  motion.reserve(series.size());
  for (const auto& s : series) motion.push_back(s.in_motion);
  w.bits(motion);
  if (any_bias) {
    std::vector<bool> present;
    present.reserve(series.size());
    for (const auto& s : series) present.push_back(s.gyro_bias_rad_s.has_value());
    w.bits(present);
    for (int axis = 0; axis < 3; ++axis) {
      write_column(w, series, [axis](const est::TruthSample& s) {
        return s.gyro_bias_rad_s ? (*s.gyro_bias_rad_s)(axis) : 0.0;
      });
    }
  }
  return w.take();
}

std::vector<est::TruthSample> decode_truth_series(std::span<const std::uint8_t> blob) {
  Reader r(blob, "truth series");
  std::uint32_t count = 0;
  const std::uint16_t flags = r.header(kTruthMagic, count);
  if ((flags & ~kTruthHasBias) != 0) {
    throw std::invalid_argument(fmt::format("truth series blob: unknown flags 0x{:04x}", flags));
  }
  const std::size_t n = count;
  // Each sample takes at least 41 bytes: refuse absurd counts before allocating.
  r.need(n * 41, "samples");
  const auto t = r.times(n);
  const auto w = r.doubles(n, "w");
  const auto x = r.doubles(n, "x");
  const auto y = r.doubles(n, "y");
  const auto z = r.doubles(n, "z");
  const auto rate = r.doubles(n, "table_rate_rad_s");
  const auto motion = r.bits(n, "in_motion");
  std::vector<bool> present;
  std::vector<double> bx, by, bz;
  if ((flags & kTruthHasBias) != 0) {
    present = r.bits(n, "bias_present");
    bx = r.doubles(n, "bias_x");
    by = r.doubles(n, "bias_y");
    bz = r.doubles(n, "bias_z");
  }
  r.finish();
  std::vector<est::TruthSample> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].t_ns = t[i];
    out[i].q_wb = Quat(w[i], x[i], y[i], z[i]);
    out[i].table_rate_rad_s = rate[i];
    out[i].in_motion = motion[i];
    if (!present.empty() && present[i]) out[i].gyro_bias_rad_s = Vec3(bx[i], by[i], bz[i]);
  }
  return out;
}

std::vector<std::uint8_t> encode_estimate_series(std::span<const est::EstimateSample> series) {
  const std::uint32_t n = checked_count(series.size(), "estimate series");
  Writer w(12 + series.size() * 64);
  w.bytes(kEstimateMagic.data(), 4);
  w.scalar(kSeriesEncodingVersion);
  w.scalar(std::uint16_t{0});
  w.scalar(n);
  std::vector<std::int64_t> t;
  t.reserve(series.size());
  for (const auto& s : series) t.push_back(s.t_ns);
  w.times(t);
  write_column(w, series, [](const est::EstimateSample& s) { return s.q_wb.w(); });
  write_column(w, series, [](const est::EstimateSample& s) { return s.q_wb.x(); });
  write_column(w, series, [](const est::EstimateSample& s) { return s.q_wb.y(); });
  write_column(w, series, [](const est::EstimateSample& s) { return s.q_wb.z(); });
  for (int axis = 0; axis < 3; ++axis) {
    write_column(w, series, [axis](const est::EstimateSample& s) { return s.gyro_bias(axis); });
  }
  write_column(w, series, [](const est::EstimateSample& s) { return s.flags; });
  return w.take();
}

std::vector<est::EstimateSample> decode_estimate_series(std::span<const std::uint8_t> blob) {
  Reader r(blob, "estimate series");
  std::uint32_t count = 0;
  const std::uint16_t flags = r.header(kEstimateMagic, count);
  if (flags != 0) {
    throw std::invalid_argument(fmt::format("estimate series blob: unknown flags 0x{:04x}", flags));
  }
  const std::size_t n = count;
  r.need(n * 61, "samples");
  const auto t = r.times(n);
  const auto w = r.doubles(n, "w");
  const auto x = r.doubles(n, "x");
  const auto y = r.doubles(n, "y");
  const auto z = r.doubles(n, "z");
  const auto bx = r.doubles(n, "bias_x");
  const auto by = r.doubles(n, "bias_y");
  const auto bz = r.doubles(n, "bias_z");
  std::vector<std::uint32_t> f(n);
  if (n > 0) r.bytes(f.data(), n * sizeof(std::uint32_t), "flags");
  r.finish();
  std::vector<est::EstimateSample> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].t_ns = t[i];
    out[i].q_wb = Quat(w[i], x[i], y[i], z[i]);
    out[i].gyro_bias = Vec3(bx[i], by[i], bz[i]);
    out[i].flags = f[i];
  }
  return out;
}

}  // namespace imurig::db
