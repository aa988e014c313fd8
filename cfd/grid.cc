#include "cfd/grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace aeroblocks::cfd {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Geometric stretching ratio r with mu1 (r^n - 1) / (r - 1) = total.
double stretching_ratio(double mu1, int n, double total) {
  auto sum = [&](double r) {
    return std::abs(r - 1.0) < 1e-12 ? mu1 * n : mu1 * (std::pow(r, n) - 1.0) / (r - 1.0);
  };
  double lo = 0.2, hi = 5.0;
  if (sum(lo) > total || sum(hi) < total)
    throw std::invalid_argument("grid: the wall spacing cannot reach the far field in nj cells");
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sum(mid) < total ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

void compute_metrics(OGrid& g) {
  const int ni = g.ni, nj = g.nj;
  // Cells: area (shoelace; nodes are clockwise in this orientation) and centroid.
  g.area.resize(ni * nj);
  g.cell_x.resize(ni * nj);
  g.cell_y.resize(ni * nj);
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const double x[4] = {g.node_xi(i, j), g.node_xi(i + 1, j), g.node_xi(i + 1, j + 1), g.node_xi(i, j + 1)};
      const double y[4] = {g.node_yi(i, j), g.node_yi(i + 1, j), g.node_yi(i + 1, j + 1), g.node_yi(i, j + 1)};
      double a2 = 0.0, mx = 0.0, my = 0.0;
      for (int k = 0; k < 4; ++k) {
        const int l = (k + 1) % 4;
        const double cr = x[k] * y[l] - x[l] * y[k];
        a2 += cr;
        mx += (x[k] + x[l]) * cr;
        my += (y[k] + y[l]) * cr;
      }
      const double area = -0.5 * a2;
      if (!(area > 0.0))
        throw std::invalid_argument("grid: folded cell (" + std::to_string(i) + ", " + std::to_string(j) +
                                    "); try a smaller wall spacing or another clustering");
      const int c = j * ni + i;
      g.area[c] = area;
      g.cell_x[c] = mx / (3.0 * a2);
      g.cell_y[c] = my / (3.0 * a2);
    }

  // Faces: i-faces along the nodes (i, j) -> (i, j+1), normal (-ey, ex) points to +i;
  // j-faces along (i, j) -> (i+1, j), normal (ey, -ex) points to +j.
  const int nfi = (ni + 1) * nj, nfj = ni * (nj + 1);
  g.fi_nx.resize(nfi), g.fi_ny.resize(nfi), g.fi_len.resize(nfi), g.fi_x.resize(nfi), g.fi_y.resize(nfi);
  g.fj_nx.resize(nfj), g.fj_ny.resize(nfj), g.fj_len.resize(nfj), g.fj_x.resize(nfj), g.fj_y.resize(nfj);
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i <= ni; ++i) {
      const int ii = i % ni;  // face ni is face 0: identical metrics
      const double ex = g.node_xi(ii, j + 1) - g.node_xi(ii, j), ey = g.node_yi(ii, j + 1) - g.node_yi(ii, j);
      const double len = std::hypot(ex, ey);
      const int f = j * (ni + 1) + i;
      g.fi_len[f] = len;
      g.fi_nx[f] = -ey / len;
      g.fi_ny[f] = ex / len;
      g.fi_x[f] = 0.5 * (g.node_xi(ii, j + 1) + g.node_xi(ii, j));
      g.fi_y[f] = 0.5 * (g.node_yi(ii, j + 1) + g.node_yi(ii, j));
    }
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const double ex = g.node_xi(i + 1, j) - g.node_xi(i, j), ey = g.node_yi(i + 1, j) - g.node_yi(i, j);
      const double len = std::hypot(ex, ey);
      const int f = j * ni + i;
      g.fj_len[f] = len;
      g.fj_nx[f] = ey / len;
      g.fj_ny[f] = -ex / len;
      g.fj_x[f] = 0.5 * (g.node_xi(i + 1, j) + g.node_xi(i, j));
      g.fj_y[f] = 0.5 * (g.node_yi(i + 1, j) + g.node_yi(i, j));
    }
}

OGrid coarsen(const OGrid& fine) {
  if (fine.ni % 2 != 0 || fine.nj % 2 != 0) throw std::invalid_argument("grid: cannot coarsen an odd grid");
  OGrid g;
  g.ni = fine.ni / 2;
  g.nj = fine.nj / 2;
  g.farfield_radius = fine.farfield_radius;
  g.node_x.resize((g.ni + 1) * (g.nj + 1));
  g.node_y.resize((g.ni + 1) * (g.nj + 1));
  for (int j = 0; j <= g.nj; ++j)
    for (int i = 0; i <= g.ni; ++i) {
      g.node_x[j * (g.ni + 1) + i] = fine.node_xi(2 * i, 2 * j);
      g.node_y[j * (g.ni + 1) + i] = fine.node_yi(2 * i, 2 * j);
    }
  compute_metrics(g);
  return g;
}

OGrid make_ogrid(const Airfoil& airfoil, const GridSpec& spec) {
  if (spec.ni < 16 || spec.ni % 2 != 0)
    throw std::invalid_argument("grid: ni must be even and at least 16, got " + std::to_string(spec.ni));
  if (spec.nj < 4) throw std::invalid_argument("grid: nj must be at least 4, got " + std::to_string(spec.nj));
  if (!(spec.farfield_radius >= 2.0))
    throw std::invalid_argument("grid: far-field radius must be at least 2 chords");
  if (!(std::abs(spec.tangential_clustering) < 1.0))
    throw std::invalid_argument("grid: tangential clustering must be in (-1, 1)");
  if (spec.wall_spacing < 0.0) throw std::invalid_argument("grid: wall spacing must be positive");

  const int ni = spec.ni, nj = spec.nj;
  OGrid g;
  g.ni = ni;
  g.nj = nj;
  g.farfield_radius = spec.farfield_radius;

  // Stations around the airfoil and the thickness correction at each.
  std::vector<double> phi(ni), cx(ni), cy(ni);
  double mu0 = 0.2;
  for (int i = 0; i < ni; ++i) {
    const double psi = 2.0 * kPi * i / ni;
    phi[i] = psi - 0.5 * spec.tangential_clustering * std::sin(2.0 * psi);
    const double xs = 0.5 * (1.0 + std::cos(phi[i]));
    const bool upper = phi[i] <= kPi;
    const Point2 w = i == 0 ? Point2{1.0, 0.0} : airfoil.surface(xs, upper);
    cx[i] = w.x - xs;
    cy[i] = w.y;
    // The correction must decay slowly enough that mu-lines stay monotone in y:
    // 1/2 |sin phi| > |cy| / mu0 at the wall, with a safety factor.
    const double s = std::abs(std::sin(phi[i]));
    if (s > 1e-3) mu0 = std::max(mu0, 2.5 * 2.0 * std::abs(cy[i]) / s);
  }

  auto node = [&](int i, double mu) {
    const double decay = std::exp(-mu / mu0);
    return Point2{0.5 + 0.5 * std::cosh(mu) * std::cos(phi[i]) + cx[i] * decay,
                  0.5 * std::sinh(mu) * std::sin(phi[i]) + cy[i] * decay};
  };

  // First layer: the requested wall distance at mid-chord (upper side).
  const double d1 = spec.wall_spacing > 0.0 ? spec.wall_spacing : kPi / (2.0 * ni);
  const int i_mid = ni / 4;
  const Point2 w_mid = node(i_mid, 0.0);
  auto wall_distance = [&](double mu) {
    const Point2 p = node(i_mid, mu);
    return std::hypot(p.x - w_mid.x, p.y - w_mid.y);
  };
  double lo = 0.0, hi = 1.0;
  if (wall_distance(hi) < d1) throw std::invalid_argument("grid: wall spacing too large");
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (wall_distance(mid) < d1 ? lo : hi) = mid;
  }
  const double mu1 = 0.5 * (lo + hi);
  const double mu_max = std::acosh(2.0 * spec.farfield_radius);
  const double r = stretching_ratio(mu1, nj, mu_max);

  std::vector<double> mu(nj + 1, 0.0);
  double step = mu1;
  for (int j = 1; j <= nj; ++j) {
    mu[j] = mu[j - 1] + step;
    step *= r;
  }
  mu[nj] = mu_max;

  const int nn = (ni + 1) * (nj + 1);
  g.node_x.resize(nn);
  g.node_y.resize(nn);
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i <= ni; ++i) {
      const Point2 p = node(i % ni, mu[j]);
      g.node_x[j * (ni + 1) + i] = p.x;
      g.node_y[j * (ni + 1) + i] = p.y;
    }

  compute_metrics(g);
  return g;
}

}  // namespace aeroblocks::cfd
