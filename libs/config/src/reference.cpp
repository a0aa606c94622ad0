// Schema::print_reference: the key reference for a terminal or for documentation.

#include <algorithm>
#include <ostream>
#include <stdexcept>

#include "value_text.hpp"
#include "wurster/config/schema.hpp"

namespace wurster::config {

namespace {

// One printed entry; every cell is already text so both formats share the work.
struct Row {
  std::string path, type, unit, def, allowed, condition, doc;
};

Row make_row(const KeySpec& spec) {
  Row row;
  row.path = spec.path;
  row.type = detail::type_name(spec.type);
  row.unit = spec.unit;
  // Choice names print bare: they are identifiers, and quotes would only add noise.
  row.def = spec.type == KeyType::kChoice ? std::get<std::string>(spec.default_value)
                                          : detail::format_value(spec.default_value);
  row.allowed = spec.type == KeyType::kChoice ? "one of: " + detail::join_names(spec.choices)
                                              : detail::range_text(spec);
  if (spec.when) row.condition = "when " + detail::when_text(*spec.when);
  row.doc = spec.doc;
  if (!spec.range_reason.empty()) {
    row.doc += (row.doc.empty() ? "" : " ") + std::string("(range: ") + spec.range_reason + ")";
  }
  return row;
}

std::string markdown_cell(const std::string& text, bool code) {
  if (text.empty()) return "";
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return code ? "`" + out + "`" : out;
}

void print_text(std::ostream& os, const std::vector<Row>& rows) {
  const std::vector<std::string> heads = {"KEY", "TYPE", "UNIT", "DEFAULT", "ALLOWED"};
  std::vector<std::size_t> width;
  width.reserve(heads.size());
  for (const auto& h : heads) width.push_back(h.size());
  auto cells = [](const Row& r) {
    return std::vector<std::string>{r.path, r.type, r.unit.empty() ? "-" : r.unit, r.def,
                                    r.allowed.empty() ? "-" : r.allowed};
  };
  for (const auto& row : rows) {
    const auto c = cells(row);
    for (std::size_t i = 0; i < c.size(); ++i) width[i] = std::max(width[i], c[i].size());
  }
  auto line = [&](const std::vector<std::string>& c) {
    std::string out;
    for (std::size_t i = 0; i < c.size(); ++i) {
      out += c[i];
      // The last column needs no padding; trailing blanks only clutter diffs.
      if (i + 1 < c.size()) out += std::string(width[i] - c[i].size() + 2, ' ');
    }
    os << out << '\n';
  };
  line(heads);
  for (const auto& row : rows) {
    line(cells(row));
    if (!row.condition.empty()) os << "    " << row.condition << '\n';
    if (!row.doc.empty()) os << "    " << row.doc << '\n';
  }
}

void print_markdown(std::ostream& os, const std::vector<Row>& rows) {
  os << "| Key | Type | Unit | Default | Allowed | Condition | Description |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    os << "| " << markdown_cell(r.path, true) << " | " << r.type << " | "
       << markdown_cell(r.unit, false) << " | " << markdown_cell(r.def, true) << " | "
       << markdown_cell(r.allowed, false) << " | " << markdown_cell(r.condition, false) << " | "
       << markdown_cell(r.doc, false) << " |\n";
  }
}

}  // namespace

void Schema::print_reference(std::ostream& os, const std::string& format) const {
  if (format != "text" && format != "markdown") {
    throw std::invalid_argument("unknown reference format '" + format + "'; valid: text, markdown");
  }
  std::vector<Row> rows;
  rows.reserve(keys_.size());
  for (const auto& spec : keys_) rows.push_back(make_row(spec));
  if (format == "text") {
    print_text(os, rows);
  } else {
    print_markdown(os, rows);
  }
}

}  // namespace wurster::config
