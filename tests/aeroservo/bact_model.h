// The BACT reference model written out in the tests, independently of the blocks: the
// parameters read straight from bact.json, the matrices of bact.md, and the linear models of
// the open loop, the analog PI loop and the digital PI loop.
#pragma once

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <complex>
#include <string>

namespace aeroblocks::testing {

// bact.json as shipped in diagrams/data.
const nlohmann::json& bact_json();
double bact(const std::string& pointer);  // e.g. bact("/structure/m/value")

struct BactMatrices {
  Eigen::Matrix2d M, C, K;           // structure
  Eigen::Matrix2d Ka, Ca, Ma;        // aero, as in bact.md (Ca, Ma without the La/V factors)
  Eigen::Vector2d Kc, Cc, Mc;
  double La = 0.0, V = 0.0;
};
BactMatrices bact_matrices(double V);

// x = [h, theta, h', theta']: the open-loop flutter matrix of bact.md's
// A(s, V) = s^2 (M - La^2/V^2 Ma) + s (C - La/V Ca) + (K - Ka) in first-order form.
Eigen::Matrix4d open_loop_matrix(double V);

// Largest real part of the eigenvalues of A that are not the structural zero of a PI whose
// integrators outnumber its outputs (|lambda| > 1e-7).
double max_real_part(const Eigen::MatrixXd& A);
// The eigenvalue of the open loop with the largest real part (the flutter mode).
std::complex<double> flutter_eigenvalue(double V);

struct PiGains {
  Eigen::Vector2d kp = Eigen::Vector2d::Zero();
  Eigen::Vector2d ki = Eigen::Vector2d::Zero();
};

// Analog loop, unsaturated: structure + aero + actuator (x1, delta, delta') + PI integrators
// on q: 9 states [h, theta, h', theta', x1, delta, delta', z_h, z_theta].
Eigen::MatrixXd analog_loop_matrix(double V, const PiGains& gains);

// Digital loop, unsaturated, exact at the sample instants: plant + actuator + anti-alias
// filters (order 2, fc) discretized with the matrix exponential (the command is held), then
// the Tustin pseudo-integrator and the Tustin PI. Returns the transition matrix over one
// period T of the state [plant 7, filters 4, pseudo-integrator 4, PI 2].
Eigen::MatrixXd digital_loop_transition(double V, const PiGains& gains, double T, double fc_hz,
                                        double wc);
// log|z| / T of the largest non-unit eigenvalue: the continuous-equivalent growth rate.
double digital_growth_rate(const Eigen::MatrixXd& transition, double T);

}  // namespace aeroblocks::testing
