// Reading a `widths` parameter (a list of port widths) for math.mux and math.demux.
#pragma once

#include <string>
#include <vector>

#include "runtime/core/params.h"

namespace aeroblocks::blocks {

// `widths` as whole numbers >= 1 (or kInheritWidth = -1 where allow_inherit). An absent value
// (null) returns {}. Also rejects giving both `widths` and `n` unless they agree.
std::vector<int> read_port_widths(const Params& params, bool allow_inherit);

}  // namespace aeroblocks::blocks
