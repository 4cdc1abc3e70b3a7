#include "estimators/param_binder.hpp"

#include <charconv>
#include <stdexcept>

namespace imurig::est {
namespace {

double parse_double(std::string_view key, std::string_view text) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) {
    throw std::invalid_argument("parameter '" + std::string(key) + "': '" + std::string(text) +
                                "' is not a number");
  }
  return value;
}

std::string format_double(double v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ec == std::errc() ? ptr : buf);
}

}  // namespace

void ParamBinder::set(std::string_view key, std::string_view value) {
  for (const Entry& e : entries_) {
    if (e.key != key) continue;
    if (e.scalar != nullptr) {
      *e.scalar = parse_double(key, value);
      return;
    }
    Vec3 v;
    std::size_t start = 0;
    for (int i = 0; i < 3; ++i) {
      const std::size_t comma = value.find(',', start);
      if ((i < 2) != (comma != std::string_view::npos)) {
        throw std::invalid_argument("parameter '" + std::string(key) +
                                    "' takes three comma-separated numbers x,y,z, got '" +
                                    std::string(value) + "'");
      }
      v[i] = parse_double(
          key, value.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                   : comma - start));
      start = comma + 1;
    }
    *e.vector = v;
    return;
  }
  std::string known;
  for (const Entry& e : entries_) known += (known.empty() ? "" : ", ") + e.key;
  throw std::invalid_argument("unknown parameter '" + std::string(key) + "' (known: " + known +
                              ")");
}

std::string ParamBinder::get(std::string_view key) const {
  for (const Entry& e : entries_) {
    if (e.key != key) continue;
    if (e.scalar != nullptr) return format_double(*e.scalar);
    return format_double(e.vector->x()) + "," + format_double(e.vector->y()) + "," +
           format_double(e.vector->z());
  }
  throw std::invalid_argument("unknown parameter '" + std::string(key) + "'");
}

}  // namespace imurig::est
