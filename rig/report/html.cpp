#include "rig/report/html.hpp"

#include <cmath>
#include <cstdint>
#include <utility>
#include <variant>

#include <fmt/format.h>

namespace imurig::report {
namespace {

// Plain, printable and readable offline; no external resources. Sized for a 1280 px window:
// the content column is at most 1200 px, tables wrap long values instead of widening the page,
// figures scale to their grid cell.
constexpr std::string_view kStyle =
    R"(*,*::before,*::after{box-sizing:border-box}
body{font-family:system-ui,'DejaVu Sans',sans-serif;line-height:1.4;margin:0 auto;
max-width:1200px;padding:1em 16px 3em;color:#1d2329;background:#fff}
h1{font-size:1.6em;margin:.3em 0 .2em}
h2{font-size:1.3em;border-bottom:2px solid #2b6cb0;padding-bottom:.15em;margin-top:1.8em}
h3{font-size:1.08em;margin:1.3em 0 .4em;color:#2b4a6b}
a{color:#2b6cb0}
table{border-collapse:collapse;margin:.5em 0 1em;font-size:.84em}
th,td{border:1px solid #cfd6de;padding:.25em .5em;text-align:right}
th{background:#edf2f7;font-weight:600}
tbody tr:nth-child(even) td{background:#f7f9fb}
td:first-child,th:first-child{text-align:left}
caption{caption-side:top;text-align:left;font-weight:600;padding:.2em 0;color:#2b4a6b}
.kv th{text-align:left;white-space:nowrap;width:1%}.kv td{text-align:left;overflow-wrap:anywhere}
.cards{display:grid;grid-template-columns:repeat(auto-fit,minmax(360px,1fr));gap:0 24px}
.figures{display:grid;grid-template-columns:repeat(auto-fit,minmax(480px,1fr));gap:16px;
margin:.5em 0 1em}
figure{margin:0;min-width:0}
figure img{display:block;width:100%;height:auto;border:1px solid #dde3ea}
figcaption{font-size:.84em;margin-top:.3em}
.note{font-size:.85em;color:#4a5561}
.links{font-size:.8em;color:#4a5561}
nav.back{font-size:.9em}
nav.toc{background:#f4f7fa;border:1px solid #dde3ea;padding:.5em 1em;margin:1em 0}
nav.toc ol{columns:2;margin:.2em 0;padding-left:0;list-style:none}
nav.toc ol ol{columns:1;padding-left:1.4em}
nav.toc li{break-inside:avoid}
details{margin:.4em 0 1em}summary{cursor:pointer;color:#2b6cb0})";

std::string slug(std::string_view text) {
  std::string out;
  for (char c : text) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (alnum) {
      out += c;
    } else if (c >= 'A' && c <= 'Z') {
      out += static_cast<char>(c - 'A' + 'a');
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out;
}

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
  std::string out = "<table>\n<thead><tr>";
  for (const io::Column& c : table.columns()) out += "<th>" + html_escape(c.name) + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  for (const std::vector<io::Cell>& row : table.rows()) {
    out += "<tr>";
    for (std::size_t i = 0; i < row.size(); ++i) {
      out += "<td>" + html_escape(cell_text(row[i], table.columns()[i].precision)) + "</td>";
    }
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string html_key_values(const std::vector<std::pair<std::string, std::string>>& rows,
                            std::string_view caption) {
  std::string out = "<table class=\"kv\">\n";
  if (!caption.empty()) out += "<caption>" + html_escape(caption) + "</caption>\n";
  for (const auto& [key, value] : rows) {
    out += "<tr><th>" + html_escape(key) + "</th><td>" + html_escape(value) + "</td></tr>\n";
  }
  return out + "</table>\n";
}

std::string html_figure(std::string_view src, std::string_view caption,
                        std::string_view links_html) {
  std::string out = "<figure><img src=\"" + html_escape(src) + "\" alt=\"" + html_escape(caption) +
                    "\"><figcaption>" + html_escape(caption);
  if (!links_html.empty())
    out += "<br><span class=\"links\">" + std::string(links_html) + "</span>";
  return out + "</figcaption></figure>\n";
}

std::string html_figure_row(std::string_view figures_html) {
  return "<div class=\"figures\">\n" + std::string(figures_html) + "</div>\n";
}

PageBuilder::PageBuilder(std::string title) : title_(std::move(title)) {}

void PageBuilder::back_link(std::string_view href, std::string_view text) {
  nav_ += "<nav class=\"back\"><a href=\"" + html_escape(href) + "\">" + html_escape(text) +
          "</a></nav>\n";
}

void PageBuilder::heading(int level, std::string_view text) {
  std::string number;
  if (level == 2) {
    ++sections_;
    subsections_ = 0;
    number = std::to_string(sections_);
  } else {
    ++subsections_;
    number = std::to_string(sections_) + "." + std::to_string(subsections_);
  }
  const std::string id = "s" + number + "-" + slug(text);
  toc_.push_back({level, id, number + " " + std::string(text)});
  body_ += fmt::format("<h{0} id=\"{1}\">{2}</h{0}>\n", level, html_escape(id),
                       html_escape(toc_.back().text));
}

void PageBuilder::section(std::string_view text) {
  heading(2, text);
}
void PageBuilder::subsection(std::string_view text) {
  heading(3, text);
}
void PageBuilder::add(std::string_view html) {
  body_ += html;
}

std::string PageBuilder::page() const {
  std::string toc = "<nav class=\"toc\"><strong>Contents</strong>\n<ol>\n";
  bool open_sub = false;
  for (std::size_t i = 0; i < toc_.size(); ++i) {
    const Entry& e = toc_[i];
    const std::string link =
        "<a href=\"#" + html_escape(e.id) + "\">" + html_escape(e.text) + "</a>";
    if (e.level == 2) {
      if (open_sub) toc += "</ol>";
      if (i > 0) toc += "</li>\n";
      toc += "<li>" + link;
      open_sub = false;
    } else {
      if (!open_sub) toc += "<ol>";
      toc += "<li>" + link + "</li>";
      open_sub = true;
    }
  }
  if (open_sub) toc += "</ol>";
  if (!toc_.empty()) toc += "</li>\n";
  toc += "</ol></nav>\n";
  return html_page(title_, nav_ + "<h1>" + html_escape(title_) + "</h1>\n" + toc + body_);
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
