#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {

ParseError::ParseError(const std::string& file, std::size_t line, std::size_t column,
                       const std::string& column_name, const std::string& what)
    : InputError(file + ":" + std::to_string(line) + ": column " + std::to_string(column) +
                 (column_name.empty() ? std::string() : " (" + column_name + ")") + ": " + what),
      line_(line),
      column_(column) {}

}  // namespace wurster::analysis
