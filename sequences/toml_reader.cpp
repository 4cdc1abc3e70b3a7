#include "sequences/toml_reader.hpp"

#include <utility>
#include <vector>

#include "sequences/suggest.hpp"
#include "sequences/toml_limits.hpp"

namespace imurig::seq {

std::string read_text_file(const std::filesystem::path& path) {
  return read_toml_file(path);  // regular files only, at most kMaxTomlFileBytes
}

toml::table parse_toml(std::string_view text, const std::string& file) {
  check_toml_limits(text, file);  // before toml++: its recursion has no depth limit of its own
  try {
    return toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw ParseError(file, TomlReader::pos(e.source()),
                     "invalid TOML: " + std::string(e.description()));
  }
}

SourcePos TomlReader::pos(const toml::source_region& region) {
  return SourcePos{region.begin.line, region.begin.column};
}

std::string_view TomlReader::type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

void TomlReader::fail(SourcePos pos, std::string message) const {
  throw ParseError(file_, pos, std::move(message));
}

void TomlReader::check_keys(const toml::table& table, std::span<const std::string_view> known,
                            std::string_view what) const {
  // toml::table iterates in key order, not file order: report the first unknown key in the file
  // so that fixing errors top to bottom works.
  const toml::key* first = nullptr;
  for (const auto& [key, value] : table) {
    bool found = false;
    for (std::string_view k : known) found = found || key.str() == k;
    if (found) continue;
    const SourcePos p = pos(key.source());
    if (first == nullptr || p.line < pos(first->source()).line ||
        (p.line == pos(first->source()).line && p.column < pos(first->source()).column)) {
      first = &key;
    }
  }
  if (first == nullptr) return;
  fail(pos(first->source()), "unknown key '" + std::string(first->str()) + "' in " +
                                 std::string(what) + suggestion_suffix(first->str(), known));
}

double TomlReader::number(const toml::node& node, std::string_view what) const {
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = node.as_floating_point()) return f->get();
  fail(node, std::string(what) + " must be a number, not " + std::string(type_name(node)));
}

std::int64_t TomlReader::integer(const toml::node& node, std::string_view what) const {
  if (const auto* i = node.as_integer()) return i->get();
  fail(node, std::string(what) + " must be an integer, not " + std::string(type_name(node)));
}

std::string TomlReader::string(const toml::node& node, std::string_view what) const {
  if (const auto* s = node.as_string()) return s->get();
  fail(node, std::string(what) + " must be a string, not " + std::string(type_name(node)));
}

bool TomlReader::boolean(const toml::node& node, std::string_view what) const {
  if (const auto* b = node.as_boolean()) return b->get();
  fail(node, std::string(what) + " must be true or false, not " + std::string(type_name(node)));
}

const toml::table& TomlReader::table(const toml::node& node, std::string_view what) const {
  if (const auto* t = node.as_table()) return *t;
  fail(node, std::string(what) + " must be a table, not " + std::string(type_name(node)));
}

const toml::array& TomlReader::array(const toml::node& node, std::string_view what) const {
  if (const auto* a = node.as_array()) return *a;
  fail(node, std::string(what) + " must be an array, not " + std::string(type_name(node)));
}

}  // namespace imurig::seq
