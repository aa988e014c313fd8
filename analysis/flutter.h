// Flutter (and static divergence) of any diagram versus a parameter: the eigenvalues of the
// linearized diagram along a sweep, tracked mode by mode (modes.h), the speeds where a mode's
// real part crosses zero upwards refined by re-linearizing at the refined values, and each
// mode named by its dominant state and low-parameter frequency.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "analysis/diagram_source.h"
#include "analysis/linearize.h"
#include "analysis/modes.h"
#include "analysis/parametric.h"

namespace aeroblocks::analysis {

struct FlutterOptions {
  std::string parameter = "V";           // as the user wrote it; resolved with the diagram
  std::vector<double> values;            // the sweep, increasing
  std::vector<Override> overrides;       // fixed overrides (--set, controller gains)
  LinearizeOptions linearize = [] {
    LinearizeOptions o;
    o.about = OperatingPoint::kEquilibrium;
    return o;
  }();
  bool detect_structure = true;          // false: re-linearize at every value (for checks)
  double refine_tolerance = 1e-4;        // bracket width of a refined crossing, parameter units
};

struct ModeInfo {
  std::string name;        // "theta mode (5.21 Hz at V = 20)"
  std::string column;      // short table column name: "theta_5.21Hz"
  std::string label;       // the dominant state's label or name
  Complex lambda0;         // at the first sweep value
  bool oscillatory = true; // complex at the first value
  bool structural_zero = false;  // |lambda| ~ 0 along the whole sweep (e.g. a free integrator)
};

struct Crossing {
  enum class Kind { kFlutter, kDivergence };
  Kind kind = Kind::kFlutter;
  int mode = -1;
  double value = 0.0;      // the refined parameter value
  double bracket = 0.0;    // width of the final bracket
  Complex lambda;          // the eigenvalue there (sigma ~ 0)
  std::string mode_name;
  int linearizations = 0;
};

struct FlutterResult {
  std::string file;
  std::string parameter;       // as given
  std::string parameter_key;   // the override it resolves to ("aero.V")
  std::string damping_definition = "g = 2 sigma / |s| (s = sigma + i omega; g < 0 stable, g = -2 zeta)";
  ModeTracks tracks;
  std::vector<ModeInfo> modes;  // one per tracked eigenvalue
  std::vector<int> reported;    // the modes in the tables: one per conjugate pair, real modes too
  std::vector<Crossing> crossings;  // increasing value
  std::string structure;        // how A(p) was evaluated
  double zero_tolerance = 0.0;
  double seconds = 0.0;

  double g(int mode, std::size_t k) const { return damping_g(tracks.lambda[mode][k], zero_tolerance); }
  const Crossing* first_flutter() const;
  nlohmann::ordered_json to_json() const;
  // v_g.csv, v_omega.csv (frequency in Hz), eigenvalues.csv (sigma, omega in rad/s), flutter.json.
  void write_tables(const std::filesystem::path& directory) const;
};

class FlutterAnalysis {
 public:
  FlutterAnalysis(std::shared_ptr<const DiagramSource> source, FlutterOptions options);

  FlutterResult run() const;
  // The linearization at one value, compiling the diagram there.
  Eigen::MatrixXd direct(double value) const;
  LinearModel model(double value) const;
  const std::string& parameter_key() const { return key_; }

 private:
  std::vector<Override> overrides_at(double value) const;

  std::shared_ptr<const DiagramSource> source_;
  FlutterOptions options_;
  std::string key_;
};

// Modes and crossings of tracked eigenvalues (shared with the design's closed loop):
// names modes from the eigenvectors of A0 = A(p[0]) and the state labels, then finds the
// upward zero crossings of the real parts, refined with `direct` (A at any p).
void name_modes(const Eigen::MatrixXd& A0, const LinearModel& labels, const std::string& parameter,
                FlutterResult& result);
void find_crossings(const std::function<Eigen::MatrixXd(double)>& direct, double tolerance, FlutterResult& result);

}  // namespace aeroblocks::analysis
