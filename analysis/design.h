// Genetic-algorithm design of the gains of a PI block (control.pi: u = (D_P + D_I/s) q) so
// that the closed loop's V-g diagram follows a user-defined target (the paper's method,
// bact.md):
//   J = 1/2 ||g - g_target||^2 / ||g_target||^2 + 1/2 ||D_P||^2 / D_max^2 + 1/2 ||D_I||^2 / D_max^2
// with g = 2 sigma/|s| of the target's modes at every value of the target's sweep.
//
// Speed: the closed-loop state matrix is built once as A(V, gains) = T0(V) + sum_j g_j Tj(V)
// (polynomial in V, affine in the gains: detected and verified by parametric.h, else every
// evaluation re-linearizes), so one evaluation of J is one small eigenvalue problem per sweep
// value plus the mode tracking.
//
// The optimizer is pagmo2's simple genetic algorithm (pagmo::sga) on a fixed number of
// islands evolved in parallel threads, with a synchronous ring migration of each island's
// best individual every few generations: the result depends on the seed, population,
// generations and islands only, never on the number of threads or their timing.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "analysis/diagram_source.h"
#include "analysis/flutter.h"
#include "analysis/genetic_algorithm.h"
#include "analysis/linearize.h"
#include "analysis/loop.h"
#include "analysis/parametric.h"

namespace aeroblocks::analysis {

// The target V-g diagram (file format in docs/analysis.md).
struct TargetMode {
  std::string name;
  double frequency_hz = 0.0;  // picks the closed-loop mode nearest this frequency at the first value
  bool at_most = false;       // "penalty": "at_most" penalizes only g above the target
  std::vector<std::pair<double, double>> table;  // (value, g), piecewise linear, constant beyond the ends
  double g_at(double value) const;
};

struct DesignTarget {
  std::string file;
  std::string description;
  std::string parameter = "V";
  std::vector<double> values;
  double d_max = 1.0;
  double gain_limit = 1.0;    // bounds of the search: |gain| <= gain_limit
  std::optional<double> other_modes_g_max = 0.0;  // every other mode must keep g <= this (null: free)
  std::vector<TargetMode> modes;
  // "tunable": {"proportional": "BLOCK.PARAM", "integral": "BLOCK.PARAM"}: the D_P and D_I of J
  // as parameter paths (any block); empty: kp and ki of the diagram's control.pi.
  std::string proportional, integral;
};
DesignTarget read_target(const std::filesystem::path& path);
DesignTarget parse_target(const nlohmann::json& document, const std::string& file);

struct JTerms {
  double J = 0.0;
  double damping = 0.0;       // 1/2 ||g - g_target||^2 / ||g_target||^2 (with the other-mode penalty)
  double proportional = 0.0;  // 1/2 ||D_P||^2 / D_max^2
  double integral = 0.0;      // 1/2 ||D_I||^2 / D_max^2
  double other_modes = 0.0;   // the part of `damping` from modes outside the target
};

// g and frequency of each target mode along the sweep.
struct DesignCurves {
  std::vector<std::vector<double>> g, f_hz;
};

struct DesignSetup {
  DesignTarget target;
  std::string controller;                 // control.pi block id; empty: the diagram's only one
  std::vector<Override> overrides;        // fixed (--set)
  LinearizeOptions linearize = [] {
    LinearizeOptions o;
    o.about = OperatingPoint::kEquilibrium;
    // The design's damping targets are continuous-time: a digital loop is refused by name.
    o.discrete = DiscretePolicy::kRefuse;
    return o;
  }();
};

class GainDesign {
 public:
  GainDesign(std::shared_ptr<const DiagramSource> source, DesignSetup setup);

  int num_gains() const { return 2 * n_; }  // [kp..., ki...]
  int num_measurements() const { return n_; }
  const std::string& controller() const { return controller_; }  // the block of D_P
  const std::string& proportional_path() const { return kp_path_; }  // "pi.kp"
  const std::string& integral_path() const { return ki_path_; }      // "pi.ki"
  const DesignTarget& target() const { return setup_.target; }
  const std::string& parameter_key() const { return key_; }
  const ParametricStateMatrix& model() const { return *model_; }

  // J at these gains; thread-safe (const, no shared scratch).
  JTerms evaluate(const Eigen::VectorXd& gains, DesignCurves* curves = nullptr) const;
  // The closed loop linearized directly (compiling the diagram) at one value.
  Eigen::MatrixXd direct(double value, const Eigen::VectorXd& gains) const;
  std::vector<Override> gain_overrides(const Eigen::VectorXd& gains) const;
  // The closed loop's flutter analysis over the target's sweep.
  FlutterResult flutter(const Eigen::VectorXd& gains) const;

 private:
  std::shared_ptr<const DiagramSource> source_;
  DesignSetup setup_;
  std::string key_, controller_, kp_path_, ki_path_;
  int n_ = 0;
  std::unique_ptr<ParametricStateMatrix> model_;
  std::vector<std::vector<Eigen::MatrixXd>> terms_;  // [sweep index][0 .. gains]
  std::vector<double> target_g_;                     // [mode * values + k]
  double target_norm2_ = 1.0;
  double zero_tolerance_ = 0.0;
};

struct DesignResult {
  Eigen::VectorXd gains;
  JTerms terms;
  long evaluations = 0;
  double seconds = 0.0;
  std::vector<double> best_by_generation;
};

// Runs the genetic algorithm (genetic_algorithm.h: InputError when its module is missing).
DesignResult optimize(const GainDesign& design, const GaOptions& options);

// Writes kp and ki into the block `controller` of a diagram file, keeping the order of its
// keys (2-space indent).
void write_gains(const std::filesystem::path& diagram, const std::string& controller, const Eigen::VectorXd& kp,
                 const Eigen::VectorXd& ki);
// The same for the parameter paths BLOCK.PARAM of D_P and D_I (lists).
void write_gain_paths(const std::filesystem::path& diagram, const std::string& proportional, const std::string& integral,
                      const Eigen::VectorXd& kp, const Eigen::VectorXd& ki);

// ====================================================================== multi-objective
// `design` with a file of format "aeroblocks-objectives/1" (docs/analysis.md): the Pareto
// front of the objectives it names over the tunable parameters it declares (BLOCK.PARAM
// paths: the design knows no block type), with constraints, by NSGA-II (pagmo::nsga2).
//
// pagmo's nsga2 refuses constrained problems (get_nic() > 0 throws), so constraints are
// penalties: every objective gets kPenalty times the summed violation, each violation
// relative to max(1, |bound|). A feasible point then dominates every infeasible one, and the
// front is the non-dominated feasible part of the final population.
//
// Speed: the closed loop on the flutter sweep, and each broken loop of a margin objective at
// its speeds, are built once as affine functions of the tunable values (A = T0 + sum x_j Tj,
// the same for B, C, D), from 1 + n linearizations per speed, verified at a mixed point; an
// evaluation is then eigenvalue problems and frequency responses of small matrices. For a
// continuous loop the flutter model is also polynomial in the swept parameter (parametric.h),
// so the crossing is refined by bisection; for a sampled-data loop it is interpolated between
// sweep values.

struct TunableParameter {
  std::string path;   // "pi.kp"
  std::string block, param;
  int width = 1;      // the diagram's value: a list of `width` numbers, or one number
  bool is_list = false;
  double lower = -1.0, upper = 1.0;
};

enum class QuantityKind { kFlutterSpeed, kGainNorm, kGainMargin, kPhaseMargin, kPeak };

struct DesignQuantity {
  QuantityKind kind = QuantityKind::kFlutterSpeed;
  std::string name;             // the column name ("flutter_speed", or the file's "name")
  std::string field;            // "objectives/0", for messages
  std::string break_port;       // margins: BLOCK.PORT[i]
  std::vector<double> values;   // margins: the speeds (the file's "sweep")
  std::string record;           // peak: a recorded column of the diagram
  double stop = 0.0;            // peak: simulated time (0: the diagram's)
  bool maximize() const { return kind == QuantityKind::kFlutterSpeed || kind == QuantityKind::kGainMargin || kind == QuantityKind::kPhaseMargin; }
};

struct DesignConstraint {
  DesignQuantity quantity;
  double at_least = -INFINITY, at_most = INFINITY;
  double violation(double value) const;  // 0 when met; relative to max(1, |bound|)
};

struct ObjectivesFile {
  std::string file, description;
  std::string parameter = "V";
  std::vector<double> values;  // the flutter sweep
  std::vector<TunableParameter> tunable;  // widths resolved by ParetoDesign
  std::vector<DesignQuantity> objectives;
  std::vector<DesignConstraint> constraints;
};
bool is_objectives_file(const std::filesystem::path& path);
ObjectivesFile read_objectives(const std::filesystem::path& path);
ObjectivesFile parse_objectives(const nlohmann::json& document, const std::string& file);

struct ParetoEvaluation {
  std::vector<double> objectives;   // natural signs and units
  std::vector<double> constraints;  // the constrained quantities
  double violation = 0.0;
  bool feasible() const { return violation == 0.0; }
};

class ParetoDesign {
 public:
  ParetoDesign(std::shared_ptr<const DiagramSource> source, ObjectivesFile objectives, std::vector<Override> fixed,
               LinearizeOptions linearize);
  ~ParetoDesign();

  int dimension() const { return dimension_; }
  const ObjectivesFile& objectives() const { return file_; }
  const std::string& parameter_key() const { return key_; }
  double sample_period() const { return sample_period_; }
  std::string describe() const;

  ParetoEvaluation evaluate(const Eigen::VectorXd& x) const;  // thread-safe
  double quantity(const DesignQuantity& q, const Eigen::VectorXd& x) const;
  // The lowest sweep value where the closed loop has a root with Re s > 0 (flutter or
  // divergence), refined between sweep values; the first value when unstable there, the
  // last when stable on the whole sweep.
  double flutter_speed(const Eigen::VectorXd& x) const;
  std::vector<Override> overrides(const Eigen::VectorXd& x) const;  // fixed + tunables

 private:
  struct AffineModel;  // T0 + sum x_j Tj of a LinearModel
  struct LoopModels;   // a margin quantity's broken loops at its speeds
  double growth(const Eigen::MatrixXd& A) const;  // largest Re s over non-zero roots
  double margin(const LoopModels& loops, bool gain, const Eigen::VectorXd& x) const;
  double peak(const DesignQuantity& q, const Eigen::VectorXd& x) const;

  std::shared_ptr<const DiagramSource> source_;
  ObjectivesFile file_;
  std::vector<Override> fixed_;
  LinearizeOptions linearize_;
  std::string key_;
  int dimension_ = 0;
  double sample_period_ = 0.0, zero_tolerance_ = 0.0;
  std::unique_ptr<ParametricStateMatrix> polynomial_;  // continuous loops, when verified
  std::vector<std::vector<Eigen::MatrixXd>> closed_terms_;  // [sweep index][0 .. dimension]
  std::vector<std::unique_ptr<LoopModels>> loops_;          // per break port and speeds (shared)
  std::vector<int> loop_of_;                                // quantity index -> loops_ index, -1
  std::vector<const DesignQuantity*> quantities_;            // objectives then constraints
};

struct ParetoPoint {
  Eigen::VectorXd x;
  ParetoEvaluation evaluation;
};

struct ParetoResult {
  std::vector<ParetoPoint> front;  // sorted by the first objective (increasing)
  int feasible_in_population = 0, population = 0;
  long evaluations = 0;
  double seconds = 0.0;
};

inline constexpr double kPenalty = 1e3;
ParetoResult pareto_front(const ParetoDesign& design, const MoOptions& options);
// The non-dominated, feasible, distinct points of `points`, sorted by the first objective.
std::vector<ParetoPoint> non_dominated(const std::vector<ParetoPoint>& points, const std::vector<DesignQuantity>& objectives);
// True when a is at least as good as b in every objective and better in one.
bool dominates(const ParetoEvaluation& a, const ParetoEvaluation& b, const std::vector<DesignQuantity>& objectives);
// --pick: "max:NAME", "min:NAME" (an objective's name) or the index in the front.
int pick_point(const ParetoResult& result, const ObjectivesFile& objectives, const std::string& rule);
// Writes the tunables' values into a diagram file (key order kept, written atomically).
void write_parameters(const std::filesystem::path& diagram, const std::vector<TunableParameter>& tunable,
                      const Eigen::VectorXd& x);

}  // namespace aeroblocks::analysis
