// The `cfd steady` and `cfd pitch` commands, driven through CLI11 as main.cc does.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cfd/euler_solver.h"
#include "editor-cli/commands.h"
#include "plot/plot.h"
#include "runtime/core/errors.h"
#include "tests/support/cli_run.h"
#include "tests/support/paths.h"
#include "tests/support/scratch.h"

namespace aeroblocks {
namespace {

std::string run(const std::vector<std::string>& args) {
  return ::aeroblocks::testing::run_in_process(cli::add_cfd_commands, args);
}

// The number after the line label `key` (labels start their lines).
double value_after(const std::string& out, const std::string& key) {
  const auto pos = ("\n" + out).find("\n" + key + " ");
  if (pos == std::string::npos) return NAN;
  return std::stod(out.substr(pos + key.size()));
}

// As the command prints coefficients (%.5f).
std::string cfd_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5f", v);
  return buf;
}

TEST(CfdCommands, SteadyPrintsCoefficientsAndWritesCp) {
  const auto cp = testing::scratch_path("aeroblocks_cfd_cli_cp.csv");
  const auto vtk = testing::scratch_path("aeroblocks_cfd_cli.vtk");
  const std::string out = run({"cfd", "steady", "--airfoil", "naca0012", "--mach", "0.5", "--alpha", "0", "--grid",
                               "64x16", "--drop", "1e-8", "--cp", cp.string(), "--vtk", vtk.string()});
  EXPECT_NEAR(value_after(out, "C_L"), 0.0, 1e-5);  // symmetric section at zero incidence
  EXPECT_EQ(value_after(out, "cells"), 64 * 16);
  EXPECT_GT(value_after(out, "iterations"), 10);
  EXPECT_LT(value_after(out, "residual"), 1e-8);
  std::ifstream in(cp);
  std::string header;
  std::getline(in, header);
  // The original columns first (older readers keep working), then C_f and y+: 0 for Euler.
  EXPECT_EQ(header, "x_over_c,y_over_c,Cp,Cf,yplus");
  int rows = 0;
  double cp_max = -10.0;
  for (std::string line; std::getline(in, line); ++rows) {
    double x, y, p, cf, yplus;
    char c1, c2, c3, c4;
    std::istringstream row(line);
    ASSERT_TRUE(row >> x >> c1 >> y >> c2 >> p >> c3 >> cf >> c4 >> yplus) << line;
    cp_max = std::max(cp_max, p);
    EXPECT_EQ(cf, 0.0);
    EXPECT_EQ(yplus, 0.0);
  }
  EXPECT_EQ(rows, 64);
  // Euler: all drag is pressure drag, and there is no y+.
  const double cd = value_after(out, "C_D");
  EXPECT_NE(out.find("(pressure " + std::string(cfd_number(cd)) + ", friction 0.00000)"), std::string::npos) << out;
  EXPECT_NE(out.find("\ny+          - (inviscid)"), std::string::npos) << out;
  // A stagnation point: isentropic C_p0 = 2/(gamma M^2) ((1 + 0.2 M^2)^3.5 - 1) = 1.064. The
  // wall-face (Riemann) pressure overshoots it on this very coarse grid (1.20 here; the
  // overshoot falls with refinement, see the slow grid-convergence test).
  EXPECT_GT(cp_max, 0.8);
  EXPECT_LT(cp_max, 1.3);
  std::ifstream v(vtk);
  std::getline(v, header);
  EXPECT_EQ(header, "# vtk DataFile Version 3.0");
  // Results come out as a CSV and a plot: -C_p against x/c beside the CSV.
  const auto png = std::filesystem::path(cp).replace_extension(".png");
  EXPECT_EQ(std::filesystem::exists(png), plot::available());
  if (plot::available()) {
    EXPECT_NE(out.find("wrote " + png.string()), std::string::npos) << out;
  }
  std::filesystem::remove(png);
  std::filesystem::remove(cp);
  std::filesystem::remove(vtk);
}

TEST(CfdCommands, PitchWritesTheHistory) {
  const auto csv = testing::scratch_path("aeroblocks_cfd_cli_pitch.csv");
  const std::string out = run({"cfd", "pitch", "--mach", "0.5", "--mean", "0", "--amplitude", "1", "--k", "0.1",
                               "--grid", "32x8", "--steps-per-cycle", "8", "--cycles", "1", "--out", csv.string()});
  EXPECT_NE(out.find("last cycle"), std::string::npos);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,cycle,alpha_deg,CL,CM,subiterations,residual_drop");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 9);  // the initial state and 8 steps
  const auto png = std::filesystem::path(csv).replace_extension(".png");  // the C_L and C_M loops
  EXPECT_EQ(std::filesystem::exists(png), plot::available());
  std::filesystem::remove(png);
  std::filesystem::remove(csv);
  // --no-plot: the CSV alone.
  run({"cfd", "pitch", "--mach", "0.5", "--mean", "0", "--amplitude", "1", "--k", "0.1", "--grid", "32x8",
       "--steps-per-cycle", "8", "--cycles", "1", "--out", csv.string(), "--no-plot"});
  EXPECT_TRUE(std::filesystem::exists(csv));
  EXPECT_FALSE(std::filesystem::exists(png));
  std::filesystem::remove(csv);
}

// The grid report comes before the run, on a grid whose first cell is known: y+ 30 at Re 1e6
// (an Euler run on a wall-resolved grid, as for an Euler-RANS comparison). Schlichting's
// c_f at mid-chord, Re_x = 5e5: 2 log10(5e5) - 0.65 = 10.747940, c_f = 10.747940^-2.3 =
// 0.0042457, sqrt(c_f / 2) = 0.0460745, y = 30 / (1e6 * 0.0460745) = 6.5112e-4 chords.
TEST(CfdCommands, GridReportBeforeTheRun) {
  const auto cp = testing::scratch_path("aeroblocks_cfd_cli_report.csv");
  const std::string out = run({"cfd", "steady", "--mach", "0.5", "--alpha", "0", "--grid", "64x40", "--iterations", "5",
                               "--reynolds", "1e6", "--yplus", "30", "--cp", cp.string(), "--no-plot"});
  const auto report = out.find("first cell  "), result = out.find("C_L  ");
  ASSERT_NE(report, std::string::npos) << out;
  EXPECT_LT(report, result);
  EXPECT_NE(out.find("(mid-chord 0.000651: y+ 30 at Re 1e+06"), std::string::npos) << out;
  // Largest first cell near mid-chord, a little above the design height there (the grid
  // line at mid-chord meets the wall 2 deg off normal): within 2 %.
  const double largest = std::stod(out.substr(out.find(" to ", report) + 4));
  EXPECT_NEAR(largest, 6.5112e-4, 0.02 * 6.5112e-4);
  EXPECT_GT(value_after(out, "stretching"), 1.0);
  EXPECT_LE(value_after(out, "stretching"), 1.3);
  EXPECT_GT(value_after(out, "aspect"), 1.0);
  EXPECT_GT(value_after(out, "wall angle"), 0.0);
  EXPECT_GE(value_after(out, "tangential"), 1.0);
  std::filesystem::remove(cp);
}

// --alpha-from continues from another incidence in steps of at most 2.5 deg: on an attached
// Euler flow the steady state is unique, so it ends where the direct run does.
TEST(CfdCommands, ContinuationEndsOnTheDirectSolution) {
  const std::vector<std::string> base = {"cfd", "steady", "--mach", "0.5", "--alpha", "4", "--grid", "64x16",
                                         "--drop", "1e-9", "--no-plot", "--threads", "1"};
  const std::string direct = run(base);
  auto continued_args = base;
  continued_args.insert(continued_args.end(), {"--alpha-from", "-1"});
  const std::string continued = run(continued_args);
  EXPECT_NE(continued.find("continued   from alpha -1 deg in 2 steps of at most 2.5 deg"), std::string::npos)
      << continued;
  EXPECT_NEAR(value_after(continued, "C_L"), value_after(direct, "C_L"), 2e-5);
  EXPECT_NEAR(value_after(continued, "C_M"), value_after(direct, "C_M"), 2e-5);
  EXPECT_GT(value_after(continued, "iterations"), value_after(direct, "iterations"));
}

// --low-mach-roe and --no-limiter reach the solver: the printed coefficients are those of the
// library run with the same SolverOptions, and differ from the default scheme's at M 0.2.
TEST(CfdCommands, LowMachOptionsReachTheSolver) {
  const std::vector<std::string> base = {"cfd", "steady", "--mach", "0.2", "--alpha", "2", "--grid", "64x16",
                                         "--iterations", "400", "--no-plot", "--threads", "1"};
  auto with_args = base;
  with_args.insert(with_args.end(), {"--low-mach-roe", "--no-limiter"});
  const std::string plain = run(base), with = run(with_args);
  cfd::GridSpec spec;
  spec.ni = 64;
  spec.nj = 16;
  cfd::SolverOptions so;
  so.threads = 1;
  so.low_mach_roe = true;
  so.limiter = false;
  cfd::EulerSolver ref(cfd::make_ogrid(cfd::Airfoil::naca4("naca0012"), spec), {0.2, 2.0, 1.4}, so);
  cfd::SteadyOptions steady;
  steady.max_iterations = 400;
  ref.solve_steady(steady);
  EXPECT_EQ(cfd_number(value_after(with, "C_L")), cfd_number(ref.coefficients().cl));
  EXPECT_GT(std::abs(value_after(with, "C_L") - value_after(plain, "C_L")), 1e-4);
}

// cfd steady --delta with --flap: the command's C_L and C_H are the library's with the same
// flap, and the moved surface's hinge moment is not transpiration's (twice it on NACA 0012).
TEST(CfdCommands, TheFlapDeflectionAndModelReachTheSolver) {
  const std::vector<std::string> base = {"cfd", "steady", "--mach", "0.3", "--alpha", "0", "--grid", "64x16",
                                         "--iterations", "300", "--no-plot", "--threads", "1", "--delta", "2"};
  auto moved_args = base;
  moved_args.insert(moved_args.end(), {"--flap", "moved-surface"});
  const std::string blown = run(base), moved = run(moved_args);
  auto hinge_moment = [](const std::string& out) {
    const auto pos = out.find("C_H ");
    return pos == std::string::npos ? NAN : std::stod(out.substr(pos + 4));
  };
  cfd::GridSpec spec;
  spec.ni = 64;
  spec.nj = 16;
  cfd::SolverOptions so;
  so.threads = 1;
  so.flap = cfd::FlapModel::moved_surface;
  cfd::EulerSolver ref(cfd::make_ogrid(cfd::Airfoil::naca4("naca0012"), spec), {0.3, 0.0, 1.4}, so);
  cfd::SteadyOptions steady;
  steady.max_iterations = 300;
  cfd::Motion m;
  m.delta = 2.0 * M_PI / 180.0;
  ref.solve_steady(steady, m);
  EXPECT_EQ(cfd_number(value_after(moved, "C_L")), cfd_number(ref.coefficients().cl));
  EXPECT_EQ(cfd_number(hinge_moment(moved)), cfd_number(ref.coefficients().ch));
  EXPECT_NE(moved.find("moved-surface"), std::string::npos) << moved;
  EXPECT_NE(blown.find("transpiration"), std::string::npos) << blown;
  EXPECT_GT(value_after(blown, "C_L"), 0.1);  // the deflection reached the transpiration flap too
  EXPECT_GT(std::abs(hinge_moment(moved) - hinge_moment(blown)), 3e-4) << moved << blown;
}

// From the free stream past a flat plate the first residual is tiny (only the wall's no-slip
// violates it) and the residual grows from it: the command says the drop from its peak as well.
TEST(CfdCommands, ResidualDropIsAlsoGivenFromItsPeak) {
  const std::string out =
      run({"cfd", "steady", "--airfoil", testing::source_dir() + "/diagrams/data/flat_plate.dat", "--mach", "0.2",
           "--alpha", "0", "--model", "rans-sa", "--reynolds", "1e7", "--grid", "64x64", "--iterations", "60",
           "--no-plot", "--threads", "1"});
  const auto pos = out.find("residual    ");
  ASSERT_NE(pos, std::string::npos) << out;
  double first = 0.0, peak = 0.0;
  char converged[32];
  ASSERT_EQ(std::sscanf(out.c_str() + pos, "residual %lf drop (%31[^;]; %lf from its peak)", &first, converged, &peak), 3)
      << out.substr(pos, 120);
  EXPECT_GT(first, 1.0);  // grew from the first cycle's
  EXPECT_LT(peak, 1.0);
}

TEST(CfdCommands, ViscousOptionErrorsNameTheOption) {
  // What is refused, and where: the option and the key words of the message.
  auto refusal = [](std::vector<std::string> extra) {
    std::vector<std::string> args = {"cfd", "steady", "--mach", "0.5", "--alpha", "0", "--grid", "64x16", "--no-plot"};
    args.insert(args.end(), extra.begin(), extra.end());
    try {
      run(args);
    } catch (const InputError& e) {
      return e.where().field + ": " + e.what();
    }
    return std::string("(accepted)");
  };
  auto expect = [&](std::vector<std::string> extra, const std::string& field, const std::string& words) {
    const std::string r = refusal(extra);
    EXPECT_EQ(r.substr(0, r.find(':')), field) << r;
    EXPECT_NE(r.find(words), std::string::npos) << r;
  };
  expect({"--model", "rans-sa"}, "--reynolds", "needs the chord Reynolds number");
  expect({"--model", "rans-sa", "--reynolds", "-6e6"}, "--reynolds", "finite and > 0, got -6e+06");
  expect({"--model", "rans-sa", "--reynolds", "0"}, "--reynolds", "finite and > 0");
  expect({"--model", "rans-sa", "--reynolds", "nan"}, "--reynolds", "finite and > 0, got nan");
  expect({"--model", "rans-sa", "--reynolds", "inf"}, "--reynolds", "finite and > 0, got inf");
  expect({"--reynolds", "6e6"}, "--reynolds", "euler model is inviscid");
  expect({"--temperature", "256"}, "--temperature", "euler model is inviscid");
  expect({"--model", "rans-sa", "--reynolds", "6e6", "--temperature", "-1"}, "--temperature", "finite and > 0");
  expect({"--yplus", "1"}, "--yplus", "give --reynolds");
  expect({"--reynolds", "6e6", "--yplus", "1", "--wall-spacing", "1e-5"}, "--yplus", "not both");
  expect({"--model", "turbulent"}, "--model", "expected euler, rans-sa or laminar");
  expect({"--clustering", "1"}, "--clustering", "in (-1, 1)");
  expect({"--alpha-from", "nan"}, "--alpha-from", "finite");
  expect({"--flap", "hinged"}, "--flap", "expected transpiration or moved-surface");
  expect({"--model", "rans-sa", "--reynolds", "6e6", "--flap", "transpiration"}, "--flap", "no steady effect");
  expect({"--delta", "45"}, "--delta", "within +/-30");
  // A grid that cannot reach the y+ (1 at Re 6e6, the default y+ of rans-sa) with nj 16:
  // named, with the cells it needs and the other way out.
  expect({"--model", "rans-sa", "--reynolds", "6e6"}, "--grid", "give --grid 64x");
  expect({"--model", "rans-sa", "--reynolds", "6e6"}, "--grid", "or a larger --yplus");
  // pitch checks the same before anything runs.
  EXPECT_THROW(run({"cfd", "pitch", "--mach", "0.5", "--grid", "32x8", "--model", "rans-sa", "--no-plot"}), InputError);
  // And the command itself exits 2 with the message on stderr.
  const auto o = testing::run_aeroblocks("cfd steady --mach 0.5 --alpha 0 --model rans-sa --no-plot");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--reynolds"), std::string::npos) << o.err;
}

TEST(CfdCommands, BadArgumentsAreInputErrors) {
  auto field = [](std::vector<std::string> args) {
    try {
      run(args);
    } catch (const InputError& e) {
      return e.where().field;
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(field({"cfd", "steady", "--mach", "0.5", "--alpha", "0", "--grid", "64by16"}), "--grid");
  EXPECT_EQ(field({"cfd", "steady", "--mach", "0.5", "--alpha", "0", "--grid", "63x16"}), "--grid");
  EXPECT_EQ(field({"cfd", "steady", "--mach", "1.5", "--alpha", "0"}), "--mach");
  EXPECT_EQ(field({"cfd", "steady", "--mach", "0.5", "--alpha", "0", "--airfoil", "/no/such.dat"}), "--airfoil");
  EXPECT_THROW(run({"cfd", "steady", "--alpha", "0"}), CLI::ParseError);  // --mach is required
}

}  // namespace
}  // namespace aeroblocks
