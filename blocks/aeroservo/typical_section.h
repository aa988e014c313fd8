// The classical nondimensional typical section (Bisplinghoff, Ashley & Halfman; Isogai 1979)
// and its conversion to the dimensional parameters of structure_2dof, quasi_steady_aero and
// cfd_euler2d, both ways (docs/blocks.md, "Typical section"). Per unit span:
//   m = mu pi rho b^2,  S_htheta = m x_alpha b,  I_theta = m r_alpha^2 b^2,
//   omega_theta = omega_alpha,  omega_h = (omega_h/omega_alpha) omega_alpha,
//   pitch axis b (1 + a) aft of the leading edge (a in semichords from mid-chord, any sign),
//   U = V* b omega_alpha sqrt(mu),  speed of sound U / Mach.
// A block reads its "section" parameter with read_section(); the members it needs and the
// dimensional parameters it then refuses are the block's business.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/core/number_text.h"
#include "runtime/core/params.h"

namespace aeroblocks::blocks {

struct TypicalSection {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double mu = kUnset;           // mass ratio m / (pi rho b^2)
  double a = kUnset;            // elastic (pitch) axis aft of mid-chord, semichords
  double x_alpha = kUnset;      // centre of gravity aft of the elastic axis, semichords
  double r_alpha2 = kUnset;     // squared radius of gyration about the elastic axis, semichords^2
  double omega_ratio = kUnset;  // omega_h / omega_alpha
  double zeta_h = 0.0, zeta_alpha = 0.0;  // structural damping ratios (g = 2 zeta)
  double b = kUnset;            // semichord (m): reference length
  double omega_alpha = kUnset;  // uncoupled pitch frequency (rad/s): reference frequency
  double rho = kUnset;          // air density (kg/m^3); or give the mass m and rho follows
  double speed_index = kUnset;  // V* = U / (b omega_alpha sqrt(mu))
  double mach = kUnset;         // free-stream Mach number (the speed of sound follows)

  static bool set(double v) { return !std::isnan(v); }
  double mass() const { return mu * M_PI * rho * b * b; }  // per unit span (kg/m)
  double static_unbalance() const { return mass() * x_alpha * b; }
  double pitch_inertia() const { return mass() * r_alpha2 * b * b; }
  double omega_h() const { return omega_ratio * omega_alpha; }
  double airspeed() const { return speed_index * b * omega_alpha * std::sqrt(mu); }
  double speed_of_sound() const { return airspeed() / mach; }
  double chord() const { return 2.0 * b; }
  // Pitch axis, fraction of the chord from the leading edge (cfd_euler2d's x_pitch_axis).
  double pitch_axis_over_chord() const { return 0.5 * (1.0 + a); }
  // The quasi-steady block's l: pitch axis to the three-quarter chord, positive aft.
  double three_quarter_chord_arm() const { return b * (0.5 - a); }
};

// The dimensional description the blocks take, for the reverse conversion.
struct DimensionalSection {
  double m = 0, S_htheta = 0, I_theta = 0, omega_h = 0, omega_theta = 0, zeta_h = 0, zeta_theta = 0;
  double b = 0, rho = 0, V = 0, speed_of_sound = 0;
  double x_pitch_axis_over_c = 0;  // pitch axis from the leading edge, fraction of the chord
};

inline DimensionalSection to_dimensional(const TypicalSection& s) {
  DimensionalSection d;
  d.m = s.mass();
  d.S_htheta = s.static_unbalance();
  d.I_theta = s.pitch_inertia();
  d.omega_h = s.omega_h();
  d.omega_theta = s.omega_alpha;
  d.zeta_h = s.zeta_h;
  d.zeta_theta = s.zeta_alpha;
  d.b = s.b;
  d.rho = s.rho;
  d.V = s.airspeed();
  d.speed_of_sound = TypicalSection::set(s.mach) ? s.speed_of_sound() : 0.0;
  d.x_pitch_axis_over_c = s.pitch_axis_over_chord();
  return d;
}

inline TypicalSection to_nondimensional(const DimensionalSection& d) {
  TypicalSection s;
  s.b = d.b;
  s.rho = d.rho;
  s.omega_alpha = d.omega_theta;
  s.mu = d.m / (M_PI * d.rho * d.b * d.b);
  s.x_alpha = d.S_htheta / (d.m * d.b);
  s.r_alpha2 = d.I_theta / (d.m * d.b * d.b);
  s.omega_ratio = d.omega_h / d.omega_theta;
  s.zeta_h = d.zeta_h;
  s.zeta_alpha = d.zeta_theta;
  s.a = 2.0 * d.x_pitch_axis_over_c - 1.0;
  s.speed_index = d.V / (d.b * d.omega_theta * std::sqrt(s.mu));
  s.mach = d.speed_of_sound > 0 ? d.V / d.speed_of_sound : TypicalSection::kUnset;
  return s;
}

// Reads the "section" object of a block: each member a number or a diagram expression
// ("speed_index": "Vstar" sweeps it). `needed` lists the members this block requires
// (besides the reference scales b, omega_alpha and rho or m, always required). Errors name
// the file, block, field "section" and the member.
inline TypicalSection read_section(const Params& p, const std::vector<std::string>& needed,
                                   const std::string& field = "section") {
  const nlohmann::json& j = p.json_value(field);
  if (!j.is_object()) p.fail(field, "expected an object such as {\"mu\": 60, \"a\": -2, ...}, got " + j.dump());
  static const std::vector<std::string> members = {"mu",     "a",    "x_alpha", "r_alpha2",    "omega_ratio", "zeta_h",
                                                   "zeta_alpha", "b", "omega_alpha", "rho", "m", "speed_index", "Mach"};
  auto number = [&](const std::string& name) {
    const nlohmann::json& v = j.at(name);
    double x = 0.0;
    if (v.is_number()) {
      x = v.get<double>();
    } else if (v.is_string()) {
      try {
        x = p.environment().expressions.evaluate(v.get<std::string>());
      } catch (const std::invalid_argument& e) {
        p.fail(field, "member '" + name + "': " + e.what());
      }
    } else {
      p.fail(field, "member '" + name + "': expected a number or an expression string, got " + v.dump());
    }
    if (!std::isfinite(x)) p.fail(field, "member '" + name + "': expected a finite number");
    return x;
  };
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(members.begin(), members.end(), it.key()) == members.end()) {
      std::string list;
      for (const auto& m : members) list += (list.empty() ? "" : ", ") + m;
      p.fail(field, "unknown member '" + it.key() + "'" + did_you_mean(it.key(), members) + "; a section takes: " + list);
    }
  }
  auto require = [&](const std::string& name, const std::string& what) {
    if (!j.contains(name)) p.fail(field, "missing member '" + name + "' (" + what + ")");
    return number(name);
  };
  auto positive = [&](const std::string& name, double v) {
    if (!(v > 0.0)) p.fail(field, "member '" + name + "' must be > 0, got " + significant(v, 10));
    return v;
  };
  TypicalSection s;
  s.mu = positive("mu", require("mu", "mass ratio m / (pi rho b^2)"));
  s.b = positive("b", require("b", "semichord, m: the reference length"));
  s.omega_alpha = positive("omega_alpha", require("omega_alpha", "pitch frequency, rad/s: the reference frequency"));
  if (j.contains("rho") == j.contains("m"))
    p.fail(field, "give exactly one of the members 'rho' (air density, kg/m^3) and 'm' (mass per unit span, kg/m; "
                  "then rho = m / (mu pi b^2))");
  s.rho = j.contains("rho") ? positive("rho", number("rho")) : positive("m", number("m")) / (s.mu * M_PI * s.b * s.b);
  auto optional = [&](const std::string& name, double& out) {
    if (j.contains(name)) out = number(name);
  };
  optional("a", s.a);
  optional("x_alpha", s.x_alpha);
  optional("r_alpha2", s.r_alpha2);
  optional("omega_ratio", s.omega_ratio);
  optional("zeta_h", s.zeta_h);
  optional("zeta_alpha", s.zeta_alpha);
  optional("speed_index", s.speed_index);
  optional("Mach", s.mach);
  static const char* what[][2] = {{"a", "pitch axis aft of mid-chord, semichords (Isogai's -2 is ahead of the leading edge)"},
                                  {"x_alpha", "centre of gravity aft of the pitch axis, semichords"},
                                  {"r_alpha2", "squared radius of gyration about the pitch axis, semichords^2"},
                                  {"omega_ratio", "omega_h / omega_alpha"},
                                  {"speed_index", "flutter speed index V* = U / (b omega_alpha sqrt(mu))"},
                                  {"Mach", "free-stream Mach number"}};
  for (const auto& name : needed) {
    if (!j.contains(name)) {
      std::string doc;
      for (const auto& w : what)
        if (name == w[0]) doc = w[1];
      p.fail(field, "missing member '" + name + "' (" + doc + ")");
    }
  }
  if (TypicalSection::set(s.r_alpha2)) positive("r_alpha2", s.r_alpha2);
  if (TypicalSection::set(s.omega_ratio)) positive("omega_ratio", s.omega_ratio);
  if (TypicalSection::set(s.speed_index)) positive("speed_index", s.speed_index);
  if (TypicalSection::set(s.mach)) positive("Mach", s.mach);
  if (s.zeta_h < 0.0 || s.zeta_alpha < 0.0) p.fail(field, "members 'zeta_h' and 'zeta_alpha' must be >= 0");
  return s;
}

// A block given a "section" refuses the dimensional parameters it replaces (one description,
// not two that may disagree).
inline void refuse_with_section(const Params& p, const std::vector<std::string>& replaced) {
  for (const auto& name : replaced)
    if (p.given(name))
      p.fail(name, "given together with \"section\": the section sets it; remove one of the two");
}

}  // namespace aeroblocks::blocks
