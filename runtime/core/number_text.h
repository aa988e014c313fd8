// Numbers as text, for messages, tables and files: one place for printf's %.*g and %.*f.
#pragma once

#include <string>

namespace aeroblocks {

// `digits` significant digits (printf "%.*g"; 17 round-trips a double; "inf", "nan" as printf).
std::string significant(double v, int digits);
// `decimals` digits after the point (printf "%.*f").
std::string fixed_decimals(double v, int decimals);

}  // namespace aeroblocks
