// Outcome of a module command: a value, or why not (timeouts, NAKs and link loss are expected
// run-time events, so they are values, not exceptions: docs/conventions.md, "Names and errors").
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

#include "firmware-protocol/messages.hpp"

namespace imurig::rig::module {

struct ClientError {
  enum class Kind {
    kTimeout,       // no answer after every retry
    kModule,        // the module answered with an ErrorResponse (module_code says which)
    kLink,          // the byte stream failed (closed, link down)
    kProtocol,      // the module speaks another protocol version, or answered nonsense
    kVerification,  // a download's CRC-32C did not match the listing
    kRefused,       // the client refuses (e.g. the Due's programming port while recording)
  };
  Kind kind = Kind::kTimeout;
  fw::ErrorCode module_code = fw::ErrorCode::kNone;
  std::string message;  // names the port and the request
};

std::string_view to_string(ClientError::Kind kind);

template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}            // NOLINT: implicit by design
  Result(ClientError error) : value_(std::move(error)) {}  // NOLINT

  bool ok() const { return std::holds_alternative<T>(value_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& {
    if (!ok()) throw std::runtime_error(error().message);
    return std::get<T>(value_);
  }
  T&& value() && {
    if (!ok()) throw std::runtime_error(error().message);
    return std::get<T>(std::move(value_));
  }
  const T* operator->() const { return &value(); }
  const ClientError& error() const { return std::get<ClientError>(value_); }

 private:
  std::variant<T, ClientError> value_;
};

struct Done {};

}  // namespace imurig::rig::module
