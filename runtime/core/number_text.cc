#include "runtime/core/number_text.h"

#include <cstdio>

namespace aeroblocks {

std::string significant(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

std::string fixed_decimals(double v, int decimals) {
  char text[400];  // %f of 1e300 has 301 digits before the point
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

}  // namespace aeroblocks
