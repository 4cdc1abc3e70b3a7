// The message of the exception that a callable throws, for tests that check what an error says.
#pragma once

#include <exception>
#include <string>

namespace imurig::test {

/// `what()` of the std::exception that f() throws, or "(no error)" when it returns.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace imurig::test
