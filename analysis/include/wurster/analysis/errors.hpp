#pragma once
// Error types of the analysis tool. InputError is a user error (bad file, bad option):
// the executable exits 2 for it. Anything else that escapes is exit 1.

#include <stdexcept>
#include <string>

namespace wurster::analysis {

/// A user error in an input file or an option; the message says what to fix.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A malformed line in a delimited text input; the message names file, line and column.
class ParseError : public InputError {
 public:
  /// Builds "<file>:<line>: column <column> (<column_name>): <what>".
  ParseError(const std::string& file, std::size_t line, std::size_t column,
             const std::string& column_name, const std::string& what);
  /// 1-based line number of the offending line.
  [[nodiscard]] std::size_t line() const { return line_; }
  /// 1-based field (column) number of the offending value.
  [[nodiscard]] std::size_t column() const { return column_; }

 private:
  std::size_t line_;
  std::size_t column_;
};

}  // namespace wurster::analysis
