// Range checks of numeric command-line options, applied by CLI11 while it parses (before a
// command runs): a value out of range is refused with the accepted range in the message
// (docs/robustness.md). CLI11's own CLI::Range lets NaN through; these do not.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace imurig::cli {

/// The output option of every command that prints results (docs/cli.md):
/// `--format table|csv|json|jsonl`, table by default. `what` is the option's help text.
CLI::Option* add_format_option(CLI::App* cmd, std::string& format,
                               const std::string& what = "Output format");

/// A finite number in [lo, hi].
CLI::Validator finite_in(double lo, double hi);

/// `--time-scale`: 0 (virtual time) when `allow_virtual`, else a finite number in
/// [campaign::kMinTimeScale, campaign::kMaxTimeScale].
CLI::Validator time_scale_check(bool allow_virtual);

/// `--seed`: decimal digits only, 0 to 2^63 − 1 (the seed is stored as a signed 64-bit integer;
/// "-5" and "99999999999999999999999" are refused instead of wrapping).
CLI::Validator seed_check();

/// An integer count (decimal digits only) in [lo, hi].
CLI::Validator count_in(long long lo, long long hi);

/// `--db` names a results database or a file to create: an existing path that is not a regular
/// file, or a file that is not empty and not SQLite's, is refused (std::runtime_error naming it)
/// before the command writes anything, so SQLite never sees it.
void refuse_non_database(const std::string& path);

}  // namespace imurig::cli
