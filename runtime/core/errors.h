// Errors that reach the user. Two kinds, because they map to two exit codes:
// InputError (bad diagram, parameter or command line: exit 2) and RunError (a run that
// started and failed: solver divergence, NaN, lost peer: exit 1).
#pragma once

#include <stdexcept>
#include <string>

namespace aeroblocks {

// Where an input error was found. Every part is optional; format() joins the ones present as
// "file: block 'id': field 'name': message", so every message names what it can.
struct ErrorLocation {
  std::string file;
  std::string block;
  std::string field;

  std::string format(const std::string& message) const;
};

class InputError : public std::runtime_error {
 public:
  InputError(const ErrorLocation& where, const std::string& message);
  explicit InputError(const std::string& message) : InputError(ErrorLocation{}, message) {}

  const ErrorLocation& where() const { return where_; }
  const std::string& bare_message() const { return bare_; }

 private:
  ErrorLocation where_;
  std::string bare_;
};

class RunError : public std::runtime_error {
 public:
  explicit RunError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace aeroblocks
