#include "rig/report/html.hpp"

#include <cmath>
#include <cstdint>
#include <variant>

#include <fmt/format.h>

namespace imurig::report {
namespace {

// Plain, printable and readable offline; no external resources.
constexpr std::string_view kStyle =
    R"(body{font-family:sans-serif;margin:1.5em auto;max-width:1200px;color:#222}
h1{font-size:1.5em}h2{font-size:1.25em;border-bottom:1px solid #ccc;margin-top:1.6em}
h3{font-size:1.05em}table{border-collapse:collapse;margin:.6em 0;font-size:.85em}
th,td{border:1px solid #bbb;padding:.2em .5em;text-align:right}th{background:#eee}
td:first-child,th:first-child{text-align:left}figure{display:inline-block;margin:.5em;vertical-align:top}
figure img{max-width:560px;border:1px solid #ddd}figcaption{font-size:.8em;max-width:560px}
.note{font-size:.85em;color:#555}nav a{margin-right:1em}.kv td{text-align:left}
.wide{overflow-x:auto})";

}  // namespace

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string cell_text(const io::Cell& cell, int precision) {
  if (const auto* s = std::get_if<std::string>(&cell)) return *s;
  if (const auto* d = std::get_if<double>(&cell)) {
    if (!std::isfinite(*d)) return "\u2013";
    return fmt::format("{:.{}f}", *d, precision);
  }
  if (const auto* i = std::get_if<std::int64_t>(&cell)) return std::to_string(*i);
  return "\u2013";
}

std::string html_table(const io::ResultTable& table) {
  std::string out = "<div class=\"wide\"><table>\n<tr>";
  for (const io::Column& c : table.columns()) out += "<th>" + html_escape(c.name) + "</th>";
  out += "</tr>\n";
  for (const std::vector<io::Cell>& row : table.rows()) {
    out += "<tr>";
    for (std::size_t i = 0; i < row.size(); ++i) {
      out += "<td>" + html_escape(cell_text(row[i], table.columns()[i].precision)) + "</td>";
    }
    out += "</tr>\n";
  }
  return out + "</table></div>\n";
}

std::string html_key_values(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string out = "<table class=\"kv\">\n";
  for (const auto& [key, value] : rows) {
    out += "<tr><th>" + html_escape(key) + "</th><td>" + html_escape(value) + "</td></tr>\n";
  }
  return out + "</table>\n";
}

std::string html_figure(std::string_view src, std::string_view caption) {
  return "<figure><img src=\"" + html_escape(src) + "\" alt=\"" + html_escape(caption) +
         "\"><figcaption>" + html_escape(caption) + "</figcaption></figure>\n";
}

std::string html_page(std::string_view title, std::string_view body_html) {
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  out += html_escape(title);
  out += "</title>\n<style>\n";
  out += kStyle;
  out += "\n</style>\n</head>\n<body>\n";
  out += body_html;
  out += "</body>\n</html>\n";
  return out;
}

}  // namespace imurig::report
