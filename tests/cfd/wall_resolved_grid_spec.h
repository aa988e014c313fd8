// The GridSpec of a wall-resolved O-grid (cfd/grid.h): ni x nj cells with the first cell sized
// for a y+ target at the chord Reynolds number, everything else at its default. One builder for
// the tests that make such grids (wall_grid_test.cc, flat_plate_case.h).
#pragma once

#include "cfd/grid.h"

namespace aeroblocks::cfd {

inline GridSpec wall_resolved_grid_spec(int ni, int nj, double yplus, double reynolds) {
  GridSpec spec;
  spec.ni = ni;
  spec.nj = nj;
  spec.yplus = yplus;
  spec.reynolds = reynolds;
  return spec;
}

}  // namespace aeroblocks::cfd
