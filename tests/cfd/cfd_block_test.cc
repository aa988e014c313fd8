// aero.cfd_euler2d through BlockHarness: declarations, forces of the initial steady state
// against the solver's own coefficients times q S (sign conventions of bact.json), the
// staggered step, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "blocks/aero/cfd_euler2d.h"
#include "runtime/core/errors.h"
#include "tests/support/block_harness.h"
#include "runtime/core/build_paths.h"
#include "tests/support/cli_run.h"
#include "tests/support/paths.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;
constexpr double kPi = 3.14159265358979323846;

// bact.json values, typed here independently of the reference look-up.
constexpr double kRho = 1.16172, kChord = 0.4053, kArea = 0.3298, kMach = 0.77, kGamma = 1.13;
constexpr double kV = 114.093, kTheta0 = 2.0 * kPi / 180.0;

nlohmann::json coarse_params() {
  return {{"reference", "bact"}, {"V", kV}, {"dt", 0.005}, {"ni", 64}, {"nj", 16}, {"theta0", kTheta0},
          {"multigrid_levels", 3}, {"threads", 1}};
}

TEST(CfdEuler2dBlock, DeclaresPortsAndItsSampleTimeWithoutBuildingTheGrid) {
  ParamEnvironment env;
  env.data_dirs = {builtin_data_dir()};
  auto block = instantiate_block("aero.cfd_euler2d", coarse_params(), env, "cfd");
  auto* cfd = dynamic_cast<blocks::CfdEuler2d*>(block.get());
  ASSERT_NE(cfd, nullptr);
  EXPECT_EQ(block->input_index("q"), 0);
  EXPECT_EQ(block->input_index("qdot"), 1);
  EXPECT_EQ(block->input_index("flap"), 2);
  EXPECT_EQ(block->outputs_decl()[block->output_index("Q")].width, 2);
  EXPECT_EQ(block->outputs_decl()[block->output_index("Ma")].width, 4);
  for (int o = 0; o < 5; ++o)
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(block->output_depends_on(o, i));  // breaks the loop
  EXPECT_EQ(block->sample_time().kind, SampleKind::kDiscrete);
  EXPECT_DOUBLE_EQ(block->sample_time().period, 0.005);
  EXPECT_TRUE(block->can_run_remotely(nullptr));
  // Reference values resolved: q = rho V^2 / 2, a = V / M.
  EXPECT_NEAR(cfd->dynamic_pressure(), 0.5 * kRho * kV * kV, 1e-9);
  EXPECT_NEAR(cfd->speed_of_sound(), kV / kMach, 1e-9);
}

TEST(CfdEuler2dBlock, ForcesAreTheSolverCoefficientsTimesDynamicPressureWithBactSigns) {
  BlockHarness h("aero.cfd_euler2d", coarse_params());
  auto& block = dynamic_cast<blocks::CfdEuler2d&>(h.block());
  ASSERT_TRUE(block.initial_solution().converged);
  h.set_input("q", {0.0, kTheta0});
  const auto Q = h.output("Q");
  const auto ma = h.output("Ma");
  const double cl = h.output("CL")[0], cm = h.output("CM")[0];

  // An independent steady solution: the same grid at incidence theta0 (a pitched grid in a
  // level stream is the same flow), moment about mid-chord.
  cfd::GridSpec spec;
  spec.ni = 64;
  spec.nj = 16;
  cfd::SolverOptions opt;
  opt.x_pivot = opt.x_moment = 0.5;
  opt.multigrid_levels = 3;
  cfd::EulerSolver ref(cfd::make_ogrid(cfd::Airfoil::naca4("naca0012"), spec), {kMach, 2.0, kGamma}, opt);
  cfd::SteadyOptions so;
  so.residual_drop = 1e-5;
  so.max_iterations = 2000;
  ref.solve_steady(so);
  EXPECT_NEAR(cl, ref.coefficients().cl, 1e-4);
  EXPECT_NEAR(cm, ref.coefficients().cm, 1e-4);

  const double q = 0.5 * kRho * kV * kV;
  EXPECT_GT(cl, 0.1);
  EXPECT_DOUBLE_EQ(Q[0], -cl * q * kArea);          // Q_h = -L (h positive down)
  EXPECT_DOUBLE_EQ(Q[1], cm * q * kArea * kChord);  // Q_theta = +M about the pitch axis
  EXPECT_GT(Q[1], 0.0);  // aerodynamic centre ahead of the mid-chord axis: nose up, as CM_alpha > 0
  for (double m : ma) EXPECT_EQ(m, 0.0);
}

TEST(CfdEuler2dBlock, StaggeredStepsHoldASteadyStateAndRespondToPitchRateAndFlap) {
  BlockHarness h("aero.cfd_euler2d", coarse_params());
  h.set_input("q", {0.0, kTheta0});
  h.set_input("qdot", {0.0, 0.0});
  h.set_input("flap", {0.0, 0.0, 0.0});
  const double cl0 = h.output("CL")[0];
  h.step_discrete();  // outputs of this hit were cl0; the state advanced with inputs at rest
  EXPECT_NEAR(h.output("CL")[0], cl0, 2e-3 * cl0);

  // Nose-up rate: the grid moves to theta + dt theta' and lift grows.
  h.set_input("qdot", {0.0, 0.5});
  for (int k = 0; k < 3; ++k) h.step_discrete();
  const double cl_pitch = h.output("CL")[0];
  EXPECT_GT(cl_pitch, cl0 + 0.01);

  // Flap trailing edge down (transpiration): more lift, hinge moment pushing it back up.
  h.set_input("q", {0.0, kTheta0});
  h.set_input("qdot", {0.0, 0.0});
  h.set_input("flap", {2.0 * kPi / 180.0, 0.0, 0.0});
  for (int k = 0; k < 4; ++k) h.step_discrete();
  EXPECT_GT(h.output("CL")[0], cl0 + 0.02);
  EXPECT_LT(h.output("hinge_moment")[0], 0.0);
  EXPECT_GT(dynamic_cast<blocks::CfdEuler2d&>(h.block()).last_step().subiterations, 0);
}

// Strong coupling repeats a step from a checkpoint: the flow field, its two time levels and
// the coefficients come back exactly, so a repeated step with the same motion is the same
// step to the bit (the solver is deterministic), and one with another motion is not.
TEST(CfdEuler2dBlock, RestoredStateRepeatsAStepExactly) {
  BlockHarness h("aero.cfd_euler2d", coarse_params());
  auto& block = dynamic_cast<blocks::CfdEuler2d&>(h.block());
  h.set_input("q", {0.0, kTheta0});
  h.set_input("qdot", {0.0, 0.4});
  h.set_input("flap", {0.0, 0.0, 0.0});
  h.step_discrete();  // a time history that is not steady: BDF2 reads two levels
  block.prepare_snapshot();
  block.save_state();
  const double cl_saved = h.output("CL")[0];
  const double rho_saved = block.solver().conserved(5, 3)[0];
  h.step_discrete();
  const double cl_first = h.output("CL")[0], ch_first = h.output("hinge_moment")[0];
  const double rho_first = block.solver().conserved(5, 3)[0];
  ASSERT_NE(cl_first, cl_saved);
  h.step_discrete();  // move on further, then roll back two steps
  block.restore_state();
  EXPECT_EQ(h.output("CL")[0], cl_saved);
  EXPECT_EQ(block.solver().conserved(5, 3)[0], rho_saved);
  h.step_discrete();
  EXPECT_EQ(h.output("CL")[0], cl_first);
  EXPECT_EQ(h.output("hinge_moment")[0], ch_first);
  EXPECT_EQ(block.solver().conserved(5, 3)[0], rho_first);
  block.restore_state();
  h.set_input("qdot", {0.0, -0.4});
  h.step_discrete();
  EXPECT_LT(h.output("CL")[0], cl_first - 1e-3);
}

TEST(CfdEuler2dBlock, BadInputNamesTheField) {
  auto field_of = [](nlohmann::json params, std::optional<SampleTime> st = std::nullopt) {
    try {
      ParamEnvironment env;
      env.data_dirs = {builtin_data_dir()};
      instantiate_block("aero.cfd_euler2d", params, env, "cfd", st);
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().block, "cfd");
      return e.where().field;
    }
    return std::string("(accepted)");
  };
  auto p = coarse_params();
  p.erase("dt");
  EXPECT_EQ(field_of(p), "dt");
  EXPECT_EQ(field_of(coarse_params(), SampleTime::discrete(0.01)), "sample_time");
  EXPECT_EQ(field_of(coarse_params(), SampleTime::continuous()), "sample_time");
  auto q = coarse_params();
  q["airfoil"] = "naca12";
  EXPECT_EQ(field_of(q), "airfoil");
  auto r = coarse_params();
  r["ni"] = 63;
  EXPECT_EQ(field_of(r), "ni");
  // dt from the diagram's sample_time alone is accepted.
  EXPECT_EQ(field_of(p, SampleTime::discrete(0.01)), "(accepted)");
}

// The viscous parameters reach the solver's flow conditions and the grid (plumbing only: the
// block is not initialized, so no viscous solution is needed).
TEST(CfdEuler2dBlock, ViscousParametersReachTheFlowConditionsAndTheGrid) {
  ParamEnvironment env;
  env.data_dirs = {builtin_data_dir()};
  auto p = coarse_params();
  p["model"] = "rans-sa";
  p["reynolds"] = 5.0e6;
  p["temperature"] = 256.0;
  p["nj"] = 96;
  auto block = instantiate_block("aero.cfd_euler2d", p, env, "cfd");
  const auto& cfd = dynamic_cast<const blocks::CfdEuler2d&>(*block);
  EXPECT_EQ(cfd.flow_conditions().model, cfd::FlowModel::rans_sa);
  EXPECT_EQ(cfd.flow_conditions().reynolds, 5.0e6);
  EXPECT_EQ(cfd.flow_conditions().temperature, 256.0);
  EXPECT_EQ(cfd.grid_spec().yplus, 1.0);  // the viscous default
  EXPECT_EQ(cfd.grid_spec().reynolds, 5.0e6);
  // Euler keeps its grid and its flow conditions' defaults.
  auto e = instantiate_block("aero.cfd_euler2d", coarse_params(), env, "cfd");
  const auto& euler = dynamic_cast<const blocks::CfdEuler2d&>(*e);
  EXPECT_EQ(euler.flow_conditions().model, cfd::FlowModel::euler);
  EXPECT_EQ(euler.grid_spec().yplus, 0.0);
  EXPECT_EQ(euler.flow_conditions().reynolds, 0.0);
  // The low-Mach options (docs/rans.md): off by default, as the solver's defaults.
  EXPECT_FALSE(euler.solver_options().low_mach_roe);
  EXPECT_TRUE(euler.solver_options().limiter);
  p["low_mach_roe"] = true;
  p["limiter"] = false;
  auto lm = instantiate_block("aero.cfd_euler2d", p, env, "cfd");
  EXPECT_TRUE(dynamic_cast<const blocks::CfdEuler2d&>(*lm).solver_options().low_mach_roe);
  EXPECT_FALSE(dynamic_cast<const blocks::CfdEuler2d&>(*lm).solver_options().limiter);
}

// The flap parameter (docs/rans.md, "The flap as a moved surface"): by model when absent
// (transpiration for euler, moved surface for rans-sa), either for euler, and transpiration on a
// viscous wall refused naming the field.
TEST(CfdEuler2dBlock, TheFlapParameterChoosesTheFlapAndRefusesTranspirationOnAViscousWall) {
  ParamEnvironment env;
  env.data_dirs = {builtin_data_dir()};
  auto flap_of = [&](const nlohmann::json& p) {
    auto b = instantiate_block("aero.cfd_euler2d", p, env, "cfd");
    return dynamic_cast<const blocks::CfdEuler2d&>(*b).solver_options().flap;
  };
  auto p = coarse_params();
  EXPECT_EQ(flap_of(p), cfd::FlapModel::by_model);
  p["flap"] = "moved-surface";
  EXPECT_EQ(flap_of(p), cfd::FlapModel::moved_surface);
  p["flap"] = "transpiration";
  EXPECT_EQ(flap_of(p), cfd::FlapModel::transpiration);
  p["model"] = "rans-sa";
  p["reynolds"] = 5.0e6;
  p["nj"] = 96;
  try {
    flap_of(p);
    ADD_FAILURE() << "transpiration accepted on the viscous wall";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "flap");
    EXPECT_NE(std::string(e.what()).find("moved-surface"), std::string::npos) << e.what();
  }
  p["flap"] = "hinged";
  try {
    flap_of(p);
    ADD_FAILURE() << "an unknown flap accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "flap");
  }
  p.erase("flap");
  EXPECT_EQ(flap_of(p), cfd::FlapModel::by_model);
}

// Euler on a wall-resolved grid (for Euler-RANS comparisons): the block runs, its drag is all
// pressure drag and it has no y+.
TEST(CfdEuler2dBlock, EulerOnAWallResolvedGridHasNoFriction) {
  auto p = coarse_params();
  p["reynolds"] = 1.0e6;
  p["yplus"] = 100.0;
  p["nj"] = 32;
  p["steady_iterations"] = 50;
  BlockHarness h("aero.cfd_euler2d", p);
  const auto& block = dynamic_cast<blocks::CfdEuler2d&>(h.block());
  EXPECT_TRUE(block.solver().grid().wall_resolved);
  // y+ 100 at Re 1e6: 100 / 1e6 / sqrt(c_f / 2), c_f(5e5) = 0.0042457 (cfd_cli_test): 2.1704e-3.
  EXPECT_NEAR(block.solver().grid().wall_spacing, 2.1704e-3, 1e-6);
  const auto& c = block.solver().coefficients();
  EXPECT_EQ(c.cd_pressure, c.cd);
  EXPECT_EQ(c.cd_friction, 0.0);
  for (const auto& s : block.solver().surface_cp()) {
    EXPECT_EQ(s.cf, 0.0);
    EXPECT_EQ(s.yplus, 0.0);
  }
}

TEST(CfdEuler2dBlock, ViscousParameterErrorsNameTheField) {
  auto refusal = [](nlohmann::json extra) {
    auto params = coarse_params();
    for (auto& [k, v] : extra.items()) params[k] = v;
    try {
      ParamEnvironment env;
      env.data_dirs = {builtin_data_dir()};
      instantiate_block("aero.cfd_euler2d", params, env, "cfd");
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().block, "cfd");
      return e.where().field + ": " + e.what();
    }
    return std::string("(accepted)");
  };
  auto expect = [&](nlohmann::json extra, const std::string& field, const std::string& words) {
    const std::string r = refusal(extra);
    EXPECT_EQ(r.substr(0, r.find(':')), field) << r;
    EXPECT_NE(r.find(words), std::string::npos) << r;
  };
  expect({{"model", "rans-sa"}, {"nj", 96}}, "reynolds", "needs the chord Reynolds number");
  expect({{"model", "rans-sa"}, {"nj", 96}, {"reynolds", -5e6}}, "reynolds", "reynolds");
  expect({{"model", "rans-sa"}, {"nj", 96}, {"reynolds", 0}}, "reynolds", "reynolds");
  expect({{"model", "rans-sa"}, {"nj", 96}, {"reynolds", "1/0"}}, "reynolds", "finite");
  expect({{"reynolds", 5e6}}, "reynolds", "euler model is inviscid");
  expect({{"temperature", 256}}, "temperature", "euler model is inviscid");
  expect({{"yplus", 1}}, "yplus", "give reynolds");
  expect({{"model", "rans-sa"}, {"reynolds", 5e6}, {"yplus", 1}, {"wall_spacing", 1e-5}}, "yplus", "not both");
  expect({{"model", "laminar-ish"}}, "model", "expected euler, rans-sa or laminar");
  expect({{"tangential_clustering", 1.0}}, "tangential_clustering", "-1 < a < 1");
  // nj 16 cannot reach y+ 1 at Re 5e6: refused at construction, naming nj and the way out.
  expect({{"model", "rans-sa"}, {"reynolds", 5e6}}, "nj", "give nj >= ");
  expect({{"model", "rans-sa"}, {"reynolds", 5e6}}, "nj", "or a larger yplus");
  EXPECT_EQ(refusal({{"model", "rans-sa"}, {"reynolds", 5e6}, {"nj", 96}}), "(accepted)");
}

// The RANS diagram of BACT compiles with its viscous parameters (validate constructs the blocks
// without initializing them), and its aero block carries the wind tunnel's Reynolds number on a
// grid that reaches y+ 1; the closed loop flies the moved-surface flap.
TEST(CfdEuler2dBlock, BactRansDiagramsCompileWithTheTunnelReynoldsNumber) {
  for (const std::string name : {"bact_rans_open_loop.json", "bact_rans_analog_pi.json"}) {
    const std::string path = testing::source_dir() + "/diagrams/" + name;
    const auto o = testing::run_aeroblocks("validate " + path);
    EXPECT_EQ(o.code, 0) << name << ": " << o.err;
    nlohmann::json doc;
    std::ifstream(path) >> doc;
    std::map<std::string, double> parameters;
    for (auto& [k, v] : doc["parameters"].items()) parameters[k] = v.get<double>();
    nlohmann::json aero;
    for (const auto& b : doc["blocks"])
      if (b["id"] == "aero") aero = b["params"];
    auto block = instantiate_block("aero.cfd_euler2d", aero,
                                   diagram_param_environment(ExpressionEvaluator(parameters), path), "aero");
    const auto& cfd = dynamic_cast<const blocks::CfdEuler2d&>(*block);
    EXPECT_EQ(cfd.flow_conditions().model, cfd::FlowModel::rans_sa) << name;
    // Re = rho V c / mu with rho = 2 q / V^2: 2 q c / (V mu) = 2 (6846.84) (0.4053) / (108.57 (1.0134e-5))
    // = 5.044e6 (docs/cfd.md).
    EXPECT_NEAR(cfd.flow_conditions().reynolds, 2.0 * 6846.84 * 0.4053 / (108.57 * 1.0134e-5), 0.01e6) << name;
    EXPECT_EQ(cfd.grid_spec().yplus, 1.0) << name;
    EXPECT_EQ(cfd::EulerSolver(cfd::make_ogrid(cfd::Airfoil::naca4("naca0012"), cfd.grid_spec()), cfd.flow_conditions(),
                               cfd.solver_options())
                  .flap_model(),
              cfd::FlapModel::moved_surface)
        << name;
    EXPECT_LE(cfd::wall_normal_layout(cfd::Airfoil::naca4("naca0012"), cfd.grid_spec()).ratio, 1.3) << name;
  }
}

}  // namespace
}  // namespace aeroblocks
