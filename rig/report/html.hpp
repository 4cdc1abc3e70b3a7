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

/// Two-column key/value table (keys and values escaped); `caption` (escaped) above it when
/// not empty.
std::string html_key_values(const std::vector<std::pair<std::string, std::string>>& rows,
                            std::string_view caption = {});

/// A figure: <figure><img src=…><figcaption>…</figcaption></figure>; `src` is a relative path
/// (escaped as an attribute), `caption` escaped text, `links_html` (already HTML) a line of
/// links under the caption.
std::string html_figure(std::string_view src, std::string_view caption,
                        std::string_view links_html = {});

/// Figures side by side: a grid of two columns at 1280 px, one on a narrow window.
std::string html_figure_row(std::string_view figures_html);

/// A page with a table of contents: sections (h2) and subsections (h3) are numbered, get ids
/// and are listed at the top in the order they were added.
class PageBuilder {
 public:
  explicit PageBuilder(std::string title);
  void back_link(std::string_view href, std::string_view text);
  void section(std::string_view heading);
  void subsection(std::string_view heading);
  void add(std::string_view html);
  std::string page() const;

 private:
  struct Entry {
    int level;
    std::string id;
    std::string text;
  };
  void heading(int level, std::string_view text);
  std::string title_;
  std::string nav_;
  std::string body_;
  std::vector<Entry> toc_;
  int sections_ = 0;
  int subsections_ = 0;
};

/// The whole page: doctype, <head> with charset, title and the inline style sheet, <body>.
std::string html_page(std::string_view title, std::string_view body_html);

}  // namespace imurig::report
