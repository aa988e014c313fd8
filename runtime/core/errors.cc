#include "runtime/core/errors.h"

namespace aeroblocks {

std::string ErrorLocation::format(const std::string& message) const {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!block.empty()) out += "block '" + block + "': ";
  if (!field.empty()) out += "field '" + field + "': ";
  return out + message;
}

InputError::InputError(const ErrorLocation& where, const std::string& message)
    : std::runtime_error(where.format(message)), where_(where), bare_(message) {}

}  // namespace aeroblocks
