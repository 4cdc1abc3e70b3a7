#include "rig/results/run_filter.hpp"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "db/records.hpp"
#include "estimators/registry.hpp"

namespace imurig::results {
namespace {

std::string trim(std::string_view text) {
  std::size_t b = 0, e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  return std::string(text.substr(b, e - b));
}

bool parse_double(std::string_view text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  const char* first = t.data() + (t.front() == '+' ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(first, t.data() + t.size(), out);
  return ec == std::errc() && ptr == t.data() + t.size() && std::isfinite(out);
}

bool all_of(std::string_view text, std::string_view allowed) {
  return !text.empty() && text.find_first_not_of(allowed) == std::string_view::npos;
}

constexpr std::string_view kHex = "0123456789abcdefABCDEF";

// A date of the calendar (2026-02-31 is not one: February 2026 has 28 days) and a time of the
// day, 00:00:00 to 23:59:59; `t` is already "YYYY-MM-DD" or "YYYY-MM-DDTHH:MM:SS" in digits.
void check_calendar(std::string_view option, std::string_view text, const std::string& t) {
  auto number = [&](std::size_t at, std::size_t n) { return std::stoi(t.substr(at, n)); };
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument(std::string(option) + " '" + std::string(text) + "': " + why);
  };
  const int year = number(0, 4);
  const int month = number(5, 2);
  const int day = number(8, 2);
  if (month < 1 || month > 12) fail("month " + std::to_string(month) + " is not 01 to 12");
  const std::chrono::year_month ym{std::chrono::year{year},
                                   std::chrono::month{static_cast<unsigned>(month)}};
  const unsigned last = static_cast<unsigned>((ym / std::chrono::last).day());
  if (day < 1 || static_cast<unsigned>(day) > last) {
    fail(fmt::format("{:04d}-{:02d} has no day {:02d} (it has {} days)", year, month, day, last));
  }
  if (t.size() == 19 && (number(11, 2) > 23 || number(14, 2) > 59 || number(17, 2) > 59)) {
    fail("time of day " + t.substr(11) + " is not 00:00:00 to 23:59:59");
  }
}

// "YYYY-MM-DD" or "YYYY-MM-DDTHH:MM[:SS]" with an optional Z, normalised to the stored form's
// prefix ("YYYY-MM-DD" or "YYYY-MM-DDTHH:MM:SS"), so plain text comparison with the stored
// "YYYY-MM-DDTHH:MM:SS.mmmZ" orders correctly.
std::string normalise_time(std::string_view option, std::string_view text) {
  std::string t = trim(text);
  if (!t.empty() && (t.back() == 'Z' || t.back() == 'z')) t.pop_back();
  auto digits = [&](std::size_t at, std::size_t n) {
    if (at + n > t.size()) return false;
    for (std::size_t i = at; i < at + n; ++i) {
      if (!std::isdigit(static_cast<unsigned char>(t[i]))) return false;
    }
    return true;
  };
  const bool date =
      t.size() >= 10 && digits(0, 4) && t[4] == '-' && digits(5, 2) && t[7] == '-' && digits(8, 2);
  bool ok = date && t.size() == 10;
  if (date && t.size() >= 16 && (t[10] == 'T' || t[10] == ' ') && digits(11, 2) && t[13] == ':' &&
      digits(14, 2)) {
    t[10] = 'T';
    if (t.size() == 16) {
      t += ":00";
      ok = true;
    } else {
      ok = t.size() == 19 && t[16] == ':' && digits(17, 2);
    }
  }
  if (!ok) {
    throw std::invalid_argument(std::string(option) + " '" + std::string(text) +
                                "': expected an ISO 8601 UTC date or time, e.g. 2026-03-01 or "
                                "2026-03-01T14:30Z");
  }
  check_calendar(option, text, t);
  return t;
}

void append(SqlWhere& where, std::string_view clause) {
  if (where.sql == "1") {
    where.sql = std::string(clause);
  } else {
    where.sql += " AND ";
    where.sql += clause;
  }
}

std::string parameter_list(std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += i ? ", ?" : "?";
  return out;
}

constexpr std::string_view kMetricOps[] = {"<=", ">=", "<", ">", "="};

}  // namespace

MetricCondition parse_metric_condition(std::string_view text) {
  for (std::string_view op : kMetricOps) {
    const std::size_t at = text.find(op);
    if (at == std::string_view::npos) continue;
    // "<" matches inside "<=": take the operator that starts first and is longest there.
    MetricCondition c;
    c.metric = trim(text.substr(0, at));
    c.op = std::string(op);
    const std::string_view rest = text.substr(at + op.size());
    if (c.metric.empty() || !parse_double(rest, c.value)) {
      throw std::invalid_argument("--where '" + std::string(text) +
                                  "': expected METRIC<VALUE (or <=, >, >=, =), e.g. "
                                  "total_error_rmse_deg<2.5");
    }
    if (c.metric.find_first_of("<>=") != std::string::npos) continue;
    return c;
  }
  throw std::invalid_argument("--where '" + std::string(text) +
                              "': no comparison; expected METRIC<VALUE (or <=, >, >=, =)");
}

void parse_rate_filter(std::string_view text, RunFilter& filter) {
  const std::size_t colon = text.find(':');
  auto fail = [&] {
    return std::invalid_argument("--rate '" + std::string(text) +
                                 "': expected a rate in °/s (90) or a range (18:90, 90:, :90)");
  };
  double v = 0.0;
  if (colon == std::string_view::npos) {
    if (!parse_double(text, v)) throw fail();
    filter.rate_min_dps = v - 1e-6;
    filter.rate_max_dps = v + 1e-6;
    return;
  }
  const std::string lo = trim(text.substr(0, colon)), hi = trim(text.substr(colon + 1));
  if (lo.empty() && hi.empty()) throw fail();
  if (!lo.empty()) {
    if (!parse_double(lo, v)) throw fail();
    filter.rate_min_dps = v;
  }
  if (!hi.empty()) {
    if (!parse_double(hi, v)) throw fail();
    filter.rate_max_dps = v;
  }
  if (filter.rate_min_dps && filter.rate_max_dps && *filter.rate_min_dps > *filter.rate_max_dps) {
    throw std::invalid_argument("--rate '" + std::string(text) + "': the range is empty (" + lo +
                                " > " + hi + ")");
  }
}

void validate(const RunFilter& f) {
  if (f.since) normalise_time("--since", *f.since);
  if (f.until) normalise_time("--until", *f.until);
  for (const std::string& s : f.statuses) {
    try {
      db::parse_run_status(s);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--status: ") + e.what());
    }
  }
  if (f.kind && *f.kind != "rotation" && *f.kind != "static") {
    throw std::invalid_argument("--kind '" + *f.kind + "': expected rotation or static");
  }
  for (const std::string& e : f.estimators) {
    if (!est::is_estimator_name(e)) {
      std::string known;
      for (std::string_view n : est::estimator_names())
        known += (known.empty() ? "" : ", ") + std::string(n);
      throw std::invalid_argument("--estimator '" + e + "': unknown estimator (known: " + known +
                                  ")");
    }
  }
  if (f.init_mode && *f.init_mode != "paper" && *f.init_mode != "aligned") {
    throw std::invalid_argument("--init '" + *f.init_mode + "': expected paper or aligned");
  }
  for (const MetricCondition& m : f.metrics) {
    bool known_op = false;
    for (std::string_view op : kMetricOps) known_op = known_op || m.op == op;
    if (m.metric.empty() || !known_op || !std::isfinite(m.value)) {
      throw std::invalid_argument("--where: malformed condition on '" + m.metric + "'");
    }
  }
}

SqlWhere run_where(const RunFilter& f) {
  validate(f);
  SqlWhere w;
  if (f.since) {
    append(w, "coalesce(r.started_at, r.created_at) >= ?");
    w.params.emplace_back(normalise_time("--since", *f.since));
  }
  if (f.until) {
    append(w, "coalesce(r.started_at, r.created_at) < ?");
    w.params.emplace_back(normalise_time("--until", *f.until));
  }
  if (f.campaign) {
    const std::string& v = *f.campaign;
    std::string clause = "(c.name = ?";
    w.params.emplace_back(v);
    if (v.size() >= 2 && v.front() == '#' && all_of(std::string_view(v).substr(1), "0123456789") &&
        v.size() <= 19) {
      clause += " OR c.id = ?";
      w.params.emplace_back(static_cast<std::int64_t>(std::stoll(v.substr(1))));
    }
    if (v.size() >= 4 && all_of(v, std::string(kHex) + "-")) {
      std::string lower = v;
      for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      clause += " OR substr(c.uuid, 1, ?) = ?";
      w.params.emplace_back(static_cast<std::int64_t>(lower.size()));
      w.params.emplace_back(lower);
    }
    append(w, clause + ")");
  }
  if (f.sequence) {
    const std::string& v = *f.sequence;
    std::string clause = "(c.sequence_path = ? OR substr(c.sequence_path, -?) = ?";
    w.params.emplace_back(v);
    w.params.emplace_back(static_cast<std::int64_t>(v.size() + 1));
    w.params.emplace_back("/" + v);
    if (v.size() >= 6 && all_of(v, kHex)) {
      std::string lower = v;
      for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      clause += " OR substr(c.sequence_sha256, 1, ?) = ?";
      w.params.emplace_back(static_cast<std::int64_t>(lower.size()));
      w.params.emplace_back(lower);
    }
    append(w, clause + ")");
  }
  if (f.rate_min_dps) {
    append(w, "r.rate_dps >= ?");
    w.params.emplace_back(*f.rate_min_dps);
  }
  if (f.rate_max_dps) {
    append(w, "r.rate_dps <= ?");
    w.params.emplace_back(*f.rate_max_dps);
  }
  if (f.module_serial) {
    append(w, "r.module_serial = ?");
    w.params.emplace_back(*f.module_serial);
  }
  if (f.module_firmware) {
    append(w, "r.module_firmware = ?");
    w.params.emplace_back(*f.module_firmware);
  }
  if (f.sensor_firmware) {
    append(w, "r.sensor_firmware = ?");
    w.params.emplace_back(*f.sensor_firmware);
  }
  if (!f.statuses.empty()) {
    append(w, "r.status IN (" + parameter_list(f.statuses.size()) + ")");
    for (const std::string& s : f.statuses) w.params.emplace_back(s);
  }
  if (f.kind) {
    append(w, "r.kind = ?");
    w.params.emplace_back(*f.kind);
  }
  if (f.latest_attempt_only) {
    append(w,
           "r.attempt = (SELECT max(x.attempt) FROM runs AS x WHERE x.campaign_id = r.campaign_id "
           "AND x.campaign_run_number = r.campaign_run_number)");
  }
  return w;
}

SqlWhere analysis_where(const RunFilter& f) {
  validate(f);
  SqlWhere w;
  if (!f.estimators.empty()) {
    append(w, "a.estimator IN (" + parameter_list(f.estimators.size()) + ")");
    for (const std::string& e : f.estimators) w.params.emplace_back(e);
  }
  if (f.init_mode) {
    append(w, "a.init_mode = ?");
    w.params.emplace_back(*f.init_mode);
  }
  for (const MetricCondition& m : f.metrics) {
    // The operator comes from the fixed list validate() checked, never from the user's text.
    append(w,
           "EXISTS (SELECT 1 FROM metrics AS m WHERE m.analysis_id = a.id AND m.name = ? AND "
           "m.value " +
               m.op + " ?)");
    w.params.emplace_back(m.metric);
    w.params.emplace_back(m.value);
  }
  return w;
}

SqlWhere run_with_analysis_where(const RunFilter& f) {
  SqlWhere w = run_where(f);
  const SqlWhere a = analysis_where(f);
  if (a.sql == "1") return w;
  append(w, "EXISTS (SELECT 1 FROM analyses AS a WHERE a.run_id = r.id AND " +
                std::string(kNewestAnalysisSql) + " AND " + a.sql + ")");
  w.params.insert(w.params.end(), a.params.begin(), a.params.end());
  return w;
}

std::string_view runs_campaigns_join(const RunFilter& filter) {
  return filter.campaign || filter.sequence ? "JOIN" : "CROSS JOIN";
}

int bind_all(db::Statement& st, const SqlWhere& where, int first) {
  int index = first;
  for (const SqlValue& v : where.params) {
    if (std::holds_alternative<std::int64_t>(v)) {
      st.bind_int(index, std::get<std::int64_t>(v));
    } else if (std::holds_alternative<double>(v)) {
      st.bind_double(index, std::get<double>(v));
    } else {
      st.bind_text(index, std::get<std::string>(v));
    }
    ++index;
  }
  return index;
}

}  // namespace imurig::results
