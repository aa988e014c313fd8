// Dual time stepping on the moving grid: geometric conservation (free stream preserved to
// round-off while the grid pitches and plunges), the two-buffer step used by the block, and
// the response to pitch against the steady lift slope.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "cfd/euler_solver.h"

// Counts heap allocations while enabled (the block's discrete_update must not allocate).
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace aeroblocks::cfd {
namespace {

OGrid grid(int ni, int nj) {
  GridSpec spec;
  spec.ni = ni;
  spec.nj = nj;
  return make_ogrid(Airfoil::naca4("naca0012"), spec);
}

TEST(EulerUnsteady, FreeStreamIsPreservedOnAPitchingAndPlungingGrid) {
  SolverOptions opt;
  opt.wall_is_farfield = true;  // no body: uniform flow is the exact solution
  opt.x_pivot = 0.3;
  EulerSolver s(grid(64, 16), {0.7, 3.0, 1.4}, opt);
  StepOptions step;
  step.max_subiterations = 5;
  const double omega = 0.4, dt = 0.6;
  for (int n = 1; n <= 12; ++n) {
    const double t = n * dt;
    Motion m;
    m.theta = 0.4 * std::sin(omega * t);  // large motions: 23 deg, half a chord
    m.thetadot = 0.4 * omega * std::cos(omega * t);
    m.h = 0.5 * std::sin(0.7 * omega * t);
    m.hdot = 0.35 * omega * std::cos(0.7 * omega * t);
    s.advance(dt, m, step);
  }
  EXPECT_LT(s.max_deviation_from_freestream(), 1e-12);
  EXPECT_NEAR(s.time(), 12 * dt, 1e-12);
}

TEST(EulerUnsteady, NextStateIsSeparateUntilCommitted) {
  EulerSolver s(grid(64, 16), {0.6, 0.0, 1.4});
  SteadyOptions so;
  so.residual_drop = 1e-6;
  s.solve_steady(so);
  const double cl0 = s.coefficients().cl;
  Motion m;
  m.theta = 0.02;
  m.thetadot = 0.01;
  StepOptions step;
  s.advance_into_next(0.5, m, step);
  EXPECT_EQ(s.coefficients().cl, cl0);  // the current state is untouched
  EXPECT_EQ(s.time(), 0.0);
  s.advance_into_next(0.5, m, step);  // recomputed from the same current state
  s.commit_next();
  const double cl1 = s.coefficients().cl;
  EXPECT_GT(cl1, cl0 + 1e-3);  // nose up: more lift
  EXPECT_DOUBLE_EQ(s.time(), 0.5);

  EulerSolver ref(grid(64, 16), {0.6, 0.0, 1.4});
  ref.solve_steady(so);
  ref.advance(0.5, m, step);
  EXPECT_EQ(ref.coefficients().cl, cl1);
}

// Also with the flap a moved surface, whose grid deforms every step (metrics, swept areas, the
// viscous geometry and the wall distance recomputed in place).
TEST(EulerUnsteady, DualTimeStepsDoNotAllocate) {
  for (const bool moved : {false, true})
    for (const bool laminar : {false, true}) {
      if (laminar && !moved) continue;  // the viscous models take the moved surface only
      SolverOptions opt;
      opt.threads = 2;  // the pool's dispatch is in the loop too
      opt.flap = moved ? FlapModel::moved_surface : FlapModel::transpiration;
      FlowConditions flow{0.7, 1.0, 1.4};
      if (laminar) {
        flow.model = FlowModel::laminar;
        flow.reynolds = 5000.0;
        opt.flap = FlapModel::by_model;
      }
      EulerSolver s(grid(64, 16), flow, opt);
      Motion m;
      StepOptions step;
      step.max_subiterations = 3;
      s.advance(0.5, m, step);  // warm up
      g_allocations = 0;
      g_counting = true;
      for (int n = 0; n < 3; ++n) {
        m.theta = 0.01 * n;
        m.thetadot = 0.01;
        m.delta = 0.02 + 0.01 * n;
        m.deltadot = 0.02;
        s.advance_into_next(0.5, m, step);
        s.commit_next();
      }
      g_counting = false;
      EXPECT_EQ(g_allocations.load(), 0) << "moved " << moved << " laminar " << laminar;
    }
}

// Held at a new pitch angle, the unsteady solution settles to the steady solution at that
// angle: a large step (dual time) reaches it in a few physical steps.
TEST(EulerUnsteady, HeldPitchSettlesToTheSteadySolution) {
  const double theta = 1.0 * 3.14159265358979323846 / 180.0;
  EulerSolver s(grid(64, 16), {0.5, 0.0, 1.4});
  SteadyOptions so;
  so.residual_drop = 1e-8;
  s.solve_steady(so);
  Motion m;
  m.theta = theta;
  StepOptions step;
  step.max_subiterations = 60;
  step.subiteration_drop = 1e-4;
  for (int n = 0; n < 30; ++n) s.advance(20.0, m, step);
  EulerSolver steady(grid(64, 16), {0.5, 1.0, 1.4});
  steady.solve_steady(so);
  EXPECT_NEAR(s.coefficients().cl, steady.coefficients().cl, 2e-3 * steady.coefficients().cl);
  // The same relative bound as C_L above, on C_M itself (measured: 2.9e-7 relative; the
  // old bound, 2e-3 * C_L, was 34 times |C_M| and so allowed any sign or size of moment).
  EXPECT_NEAR(s.coefficients().cm, steady.coefficients().cm, 2e-3 * std::abs(steady.coefficients().cm));
}

}  // namespace
}  // namespace aeroblocks::cfd
