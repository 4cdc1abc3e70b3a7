// Binds `--param key=value` overrides to fields of an estimator's Params struct, so every
// estimator documents and exposes its parameters the same way. Vectors are written "x,y,z".
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "estimators/types.hpp"

namespace imurig::est {

class ParamBinder {
 public:
  struct Entry {
    std::string key;
    std::string doc;  // meaning and SI unit
    double* scalar = nullptr;
    Vec3* vector = nullptr;
  };

  void bind(std::string key, double& field, std::string doc) {
    entries_.push_back({std::move(key), std::move(doc), &field, nullptr});
  }
  void bind(std::string key, Vec3& field, std::string doc) {
    entries_.push_back({std::move(key), std::move(doc), nullptr, &field});
  }

  /// Sets `key` from its text value. Throws std::invalid_argument naming the key (and listing
  /// the known keys) when the key is unknown or the value does not parse.
  void set(std::string_view key, std::string_view value);

  /// Current value of `key` as text (shortest round-trip form), for logs and the database.
  std::string get(std::string_view key) const;

  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
};

}  // namespace imurig::est
