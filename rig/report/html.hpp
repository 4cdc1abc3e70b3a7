// HTML building blocks of the reports (rig/report/*): escaping of every text that comes from the
// database or the user, result tables as <table>, and the page frame with its inline style sheet.
// Pages are self-contained for offline use: no scripts, no fonts, no network; images are
// referenced by relative path.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rig/io/result_table.hpp"

namespace imurig::report {

/// Text for HTML element content and attribute values: & < > " ' escaped.
std::string html_escape(std::string_view text);

/// One cell as the text table shows it: doubles with the column's decimals, missing as "–".
std::string cell_text(const io::Cell& cell, int precision);

/// `table` as an HTML <table> with a header row; every cell escaped.
std::string html_table(const io::ResultTable& table);

/// Two-column key/value table (keys and values escaped).
std::string html_key_values(const std::vector<std::pair<std::string, std::string>>& rows);

/// A figure: <figure><img src=…><figcaption>…</figcaption></figure>; `src` is a relative path
/// (escaped as an attribute), `caption` escaped text.
std::string html_figure(std::string_view src, std::string_view caption);

/// The whole page: doctype, <head> with charset, title and the inline style sheet, <body>.
std::string html_page(std::string_view title, std::string_view body_html);

}  // namespace imurig::report
