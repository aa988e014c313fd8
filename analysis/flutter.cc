#include "analysis/flutter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"

namespace aeroblocks::analysis {

namespace {

bool is_real(Complex s) { return std::abs(s.imag()) <= 1e-12 * std::abs(s); }

// The states whose eigenvector components name a mode. Recorded positions first: labelled
// states whose derivative is another state (x_j' = x_k, like h' = hdot), of the block with
// the most of them (the structure rather than an actuator whose flap may move more than the
// wing in closed loop); else every labelled state; else every state.
std::vector<int> naming_states(const Eigen::MatrixXd& A0, const LinearModel& labels) {
  const int n = static_cast<int>(A0.rows());
  auto block_of = [&](int j) {
    const auto& name = labels.state_names[static_cast<std::size_t>(j)];
    return name.substr(0, name.rfind(".x["));
  };
  std::map<std::string, std::vector<int>> positions;
  std::vector<int> labelled;
  for (int j = 0; j < n; ++j) {
    if (labels.state_labels[static_cast<std::size_t>(j)].empty()) continue;
    labelled.push_back(j);
    for (int k = 0; k < n; ++k) {
      Eigen::RowVectorXd unit = Eigen::RowVectorXd::Zero(n);
      unit[k] = 1.0;
      if (k != j && (A0.row(j) - unit).cwiseAbs().maxCoeff() < 1e-9) {
        positions[block_of(j)].push_back(j);
        break;
      }
    }
  }
  const std::vector<int>* best = nullptr;
  for (const auto& [block, states] : positions)
    if (!best || states.size() > best->size()) best = &states;
  if (best) return *best;
  if (!labelled.empty()) return labelled;
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) all[static_cast<std::size_t>(j)] = j;
  return all;
}

}  // namespace

FlutterAnalysis::FlutterAnalysis(std::shared_ptr<const DiagramSource> source, FlutterOptions options)
    : source_(std::move(source)), options_(std::move(options)) {
  key_ = source_->resolve_parameter(options_.parameter);
  if (options_.values.size() < 3)
    throw InputError(ErrorLocation{source_->file(), "", "--sweep"}, "a sweep needs at least 3 values");
  for (std::size_t k = 1; k < options_.values.size(); ++k)
    if (!(options_.values[k] > options_.values[k - 1]))
      throw InputError(ErrorLocation{source_->file(), "", "--sweep"}, "the sweep values must increase");
}

std::vector<Override> FlutterAnalysis::overrides_at(double value) const {
  std::vector<Override> o = options_.overrides;
  o.push_back({key_, override_number(value)});
  return o;
}

Eigen::MatrixXd FlutterAnalysis::direct(double value) const {
  Linearizer lin(source_->compile(overrides_at(value)), options_.linearize);
  return lin.state_matrix();
}

LinearModel FlutterAnalysis::model(double value) const {
  Linearizer lin(source_->compile(overrides_at(value)), options_.linearize);
  return lin.linearize();
}

FlutterResult FlutterAnalysis::run() const {
  const auto started = std::chrono::steady_clock::now();
  const auto& p = options_.values;
  FlutterResult result;
  result.file = source_->file();
  result.parameter = options_.parameter;
  result.parameter_key = key_;

  const LinearModel first = model(p.front());
  if (first.A.rows() == 0) throw InputError(ErrorLocation{source_->file(), "", ""}, "the diagram has no continuous state");
  std::vector<std::vector<Complex>> eigenvalues(p.size());
  if (options_.detect_structure) {
    ParametricStateMatrix structure([this](double v, const Eigen::VectorXd&) { return direct(v); }, p.front(),
                                    p.back());
    result.structure = structure.describe();
    for (std::size_t k = 0; k < p.size(); ++k) eigenvalues[k] = ordered_eigenvalues(structure.evaluate(p[k]));
  } else {
    result.structure = "linearized directly at every point";
    for (std::size_t k = 0; k < p.size(); ++k) eigenvalues[k] = ordered_eigenvalues(direct(p[k]));
  }
  // The first point exactly as linearized (its eigenvectors name the modes).
  eigenvalues[0] = ordered_eigenvalues(first.A);
  result.tracks = track_modes(p, eigenvalues);
  result.zero_tolerance = 1e-9 * std::max(1.0, first.A.cwiseAbs().maxCoeff());
  name_modes(first.A, first, options_.parameter, result);
  find_crossings([this](double v) { return direct(v); }, options_.refine_tolerance, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

void name_modes(const Eigen::MatrixXd& A0, const LinearModel& labels, const std::string& parameter,
                FlutterResult& result) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A0, true);
  const auto values = es.eigenvalues();
  const auto vectors = es.eigenvectors();
  const int n = result.tracks.num_modes();
  const std::vector<int> candidates = naming_states(A0, labels);
  result.modes.assign(n, {});
  result.reported.clear();
  std::set<std::string> columns;
  const double p0 = result.tracks.p.front();
  for (int m = 0; m < n; ++m) {
    ModeInfo& info = result.modes[m];
    const auto& track = result.tracks.lambda[m];
    info.lambda0 = track.front();
    Eigen::Index nearest = 0;
    (values.array() - info.lambda0).abs().minCoeff(&nearest);
    int dominant = candidates.front();
    for (int j : candidates)
      if (std::abs(vectors(j, nearest)) > std::abs(vectors(dominant, nearest))) dominant = j;
    const auto& label = labels.state_labels[static_cast<std::size_t>(dominant)];
    info.label = label.empty() ? labels.state_names[static_cast<std::size_t>(dominant)] : label;
    double largest = 0.0;
    for (const auto& s : track) largest = std::max(largest, std::abs(s));
    info.structural_zero = largest <= result.zero_tolerance;
    info.oscillatory = !is_real(info.lambda0);
    const std::string at = " at " + parameter + " = " + significant(p0, 6) + ")";
    if (info.structural_zero) {
      info.name = info.label + " zero mode (s = 0" + at;
      info.column = info.label + "_zero";
    } else if (info.oscillatory) {
      const double f = frequency_hz(info.lambda0);
      info.name = info.label + " mode (" + fixed_decimals(f, 2) + " Hz" + at;
      info.column = info.label + "_" + fixed_decimals(f, 2) + "Hz";
    } else {
      info.name = info.label + " real mode (s = " + significant(info.lambda0.real(), 6) + at;
      info.column = info.label + "_real" + significant(info.lambda0.real(), 6);
    }
    std::string unique = info.column;
    for (int k = 2; columns.count(unique); ++k) unique = info.column + "_" + std::to_string(k);
    info.column = unique;
    columns.insert(unique);
    // One of each conjugate pair (the one above the real axis) plus the real modes.
    if (info.lambda0.imag() >= 0.0 || info.structural_zero) result.reported.push_back(m);
  }
}

void find_crossings(const std::function<Eigen::MatrixXd(double)>& direct, double tolerance, FlutterResult& result) {
  const auto& p = result.tracks.p;
  result.crossings.clear();
  for (int m : result.reported) {
    if (result.modes[m].structural_zero) continue;
    const auto& track = result.tracks.lambda[m];
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      const Complex la = track[k], lb = track[k + 1];
      if (!(la.real() < 0.0 && lb.real() >= 0.0)) continue;
      if (std::max(std::abs(la), std::abs(lb)) <= result.zero_tolerance) continue;
      if (la.imag() < 0.0 && lb.imag() < 0.0) continue;  // the conjugate of a reported mode
      Crossing c;
      c.mode = m;
      c.kind = is_real(lb) && is_real(la) ? Crossing::Kind::kDivergence : Crossing::Kind::kFlutter;
      const bool divergence = c.kind == Crossing::Kind::kDivergence;
      const double pa0 = p[k], pb0 = p[k + 1];
      // The mode's eigenvalue at v: the one nearest the straight line between the tracked
      // points (of the same kind: real for divergence, upper half-plane for flutter).
      auto pick = [&](double v) {
        ++c.linearizations;
        const auto eig = ordered_eigenvalues(direct(v));
        const Complex guess = la + (lb - la) * ((v - pa0) / (pb0 - pa0));
        Complex best = eig.front();
        double distance = INFINITY;
        for (const Complex& e : eig) {
          if (divergence ? !is_real(e) : e.imag() < 0.0) continue;
          const double d = std::abs(e - guess);
          if (d < distance) {
            distance = d;
            best = e;
          }
        }
        return best;
      };
      double a = pa0, b = pb0;
      double fa = pick(a).real(), fb = pick(b).real();
      if (!(fa < 0.0 && fb >= 0.0)) {  // the structured model and the direct one disagree in sign here
        fa = la.real();
        fb = lb.real();
      }
      // Regula falsi with the Illinois modification; once the estimate settles, the bracket
      // is closed around it with two evaluations.
      int side = 0;
      double previous = NAN;
      for (int iteration = 0; iteration < 60 && b - a > tolerance; ++iteration) {
        double x = (a * fb - b * fa) / (fb - fa);
        if (!(x > a && x < b)) x = 0.5 * (a + b);
        if (std::isfinite(previous) && std::abs(x - previous) < 0.25 * tolerance) {
          const double lo = std::max(a, x - 0.3 * tolerance), hi = std::min(b, x + 0.3 * tolerance);
          const double flo = pick(lo).real(), fhi = pick(hi).real();
          if (flo < 0.0 && fhi >= 0.0) {
            a = lo, fa = flo, b = hi, fb = fhi;
            break;
          }
        }
        previous = x;
        const double fx = pick(x).real();
        if (fx < 0.0) {
          a = x;
          fa = fx;
          if (side == -1) fb *= 0.5;
          side = -1;
        } else {
          b = x;
          fb = fx;
          if (side == +1) fa *= 0.5;
          side = +1;
        }
      }
      c.value = 0.5 * (a + b);
      c.bracket = b - a;
      c.lambda = pick(c.value);
      c.mode_name = result.modes[m].name;
      result.crossings.push_back(c);
    }
  }
  std::sort(result.crossings.begin(), result.crossings.end(),
            [](const Crossing& x, const Crossing& y) { return x.value < y.value; });
}

const Crossing* FlutterResult::first_flutter() const {
  for (const auto& c : crossings)
    if (c.kind == Crossing::Kind::kFlutter) return &c;
  return nullptr;
}

nlohmann::ordered_json FlutterResult::to_json() const {
  nlohmann::ordered_json j;
  j["format"] = "aeroblocks-flutter/1";
  j["file"] = file;
  j["parameter"] = parameter;
  j["parameter_key"] = parameter_key;
  j["damping"] = damping_definition;
  j["sweep"] = {{"from", tracks.p.front()}, {"to", tracks.p.back()}, {"points", tracks.p.size()}};
  j["structure"] = structure;
  const Crossing* f = first_flutter();
  j["flutter_value"] = f ? nlohmann::ordered_json(f->value) : nlohmann::ordered_json(nullptr);
  j["flutter_mode"] = f ? nlohmann::ordered_json(f->mode_name) : nlohmann::ordered_json(nullptr);
  nlohmann::ordered_json cs = nlohmann::ordered_json::array();
  for (const auto& c : crossings) {
    cs.push_back({{"kind", c.kind == Crossing::Kind::kFlutter ? "flutter" : "divergence"},
                  {"mode", modes[c.mode].name},
                  {"column", modes[c.mode].column},
                  {"value", c.value},
                  {"bracket", c.bracket},
                  {"sigma", c.lambda.real()},
                  {"omega", std::abs(c.lambda.imag())},
                  {"frequency_hz", frequency_hz(c.lambda)},
                  {"linearizations", c.linearizations}});
  }
  j["crossings"] = cs;
  nlohmann::ordered_json ms = nlohmann::ordered_json::array();
  for (int m : reported) {
    const auto& info = modes[m];
    ms.push_back({{"name", info.name},
                  {"column", info.column},
                  {"oscillatory", info.oscillatory},
                  {"sigma0", info.lambda0.real()},
                  {"omega0", std::abs(info.lambda0.imag())},
                  {"frequency0_hz", frequency_hz(info.lambda0)}});
  }
  j["modes"] = ms;
  j["seconds"] = seconds;
  return j;
}

void FlutterResult::write_tables(const std::filesystem::path& directory) const {
  std::filesystem::create_directories(directory);
  auto open = [&](const std::string& name) {
    std::ofstream out(directory / name);
    if (!out) throw RunError("cannot write " + (directory / name).string());
    return out;
  };
  auto number = [](double v) { return significant(v, 12); };
  auto vg = open("v_g.csv"), vf = open("v_omega.csv"), ev = open("eigenvalues.csv");
  vg << parameter;
  vf << parameter;
  ev << parameter;
  for (int m : reported) {
    vg << "," << modes[m].column;
    vf << "," << modes[m].column;
    ev << "," << modes[m].column << "_sigma," << modes[m].column << "_omega";
  }
  vg << "\n";
  vf << "\n";
  ev << "\n";
  for (std::size_t k = 0; k < tracks.p.size(); ++k) {
    vg << number(tracks.p[k]);
    vf << number(tracks.p[k]);
    ev << number(tracks.p[k]);
    for (int m : reported) {
      const Complex s = tracks.lambda[m][k];
      vg << "," << number(g(m, k));
      vf << "," << number(frequency_hz(s));
      ev << "," << number(s.real()) << "," << number(s.imag());
    }
    vg << "\n";
    vf << "\n";
    ev << "\n";
  }
  auto js = open("flutter.json");
  js << to_json().dump(2) << "\n";
}

}  // namespace aeroblocks::analysis
