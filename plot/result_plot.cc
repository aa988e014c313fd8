// Plotting a simulation result: which columns share a panel.
#include <algorithm>
#include <cmath>
#include <map>

#include "plot/plot.h"
#include "runtime/core/errors.h"
#include "runtime/sim/simulator.h"

namespace aeroblocks::plot {

namespace {
// "wing_q_2" -> "wing_q"; "" when the name does not end in _<digits>.
std::string vector_stem(const std::string& name) {
  const auto underscore = name.rfind('_');
  if (underscore == std::string::npos || underscore == 0 || underscore + 1 == name.size()) return "";
  for (std::size_t i = underscore + 1; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return "";
  return name.substr(0, underscore);
}
}  // namespace

Figure figure_from_columns(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& values,
                           const std::string& title) {
  if (columns.size() < 2) throw InputError(ErrorLocation{"", "", "record"}, "nothing was recorded: there is no signal to plot");
  // Groups in column order: a vector's elements together.
  std::vector<std::vector<std::size_t>> groups;
  std::map<std::string, std::size_t> group_of_stem;
  for (std::size_t c = 1; c < columns.size(); ++c) {
    const std::string stem = vector_stem(columns[c]);
    if (!stem.empty()) {
      auto [it, fresh] = group_of_stem.emplace(stem, groups.size());
      if (fresh) groups.emplace_back();
      groups[it->second].push_back(c);
    } else {
      groups.push_back({c});
    }
  }
  // Many signals: panels of up to four, and only signals of about the same size share one
  // (largest magnitudes within a factor of 5), so that none is drawn flat against another
  // (an energy in J beside angles in rad). Signals that are zero throughout go together.
  if (groups.size() > 8) {
    auto magnitude = [&](const std::vector<std::size_t>& g) {
      double m = 0.0;
      for (std::size_t c : g)
        for (double v : values[c])
          if (std::isfinite(v)) m = std::max(m, std::abs(v));
      return m;
    };
    struct Merged {
      std::vector<std::size_t> columns;
      double lo, hi;
    };
    std::vector<Merged> merged;
    for (const auto& g : groups) {
      const double m = magnitude(g);
      Merged* home = nullptr;
      for (auto& panel : merged) {
        if (panel.columns.size() + g.size() > 4) continue;
        const double lo = std::min(panel.lo, m), hi = std::max(panel.hi, m);
        if ((hi == 0.0) || (lo > 0.0 && hi <= 5.0 * lo)) {
          home = &panel;
          break;
        }
      }
      if (home == nullptr) {
        merged.push_back({{}, m, m});
        home = &merged.back();
      }
      home->columns.insert(home->columns.end(), g.begin(), g.end());
      home->lo = std::min(home->lo, m);
      home->hi = std::max(home->hi, m);
    }
    groups.clear();
    for (auto& panel : merged) groups.push_back(std::move(panel.columns));
  }
  Figure figure;
  figure.title = title;
  figure.x_label = columns[0] == "t" ? "t [s]" : columns[0];
  for (const auto& g : groups) {
    Panel panel;
    for (std::size_t c : g) panel.series.push_back({columns[c], values[0], values[c], ""});
    if (g.size() == 1) panel.y_label = columns[g[0]];
    else if (const std::string stem = vector_stem(columns[g[0]]); !stem.empty() && stem == vector_stem(columns[g.back()]))
      panel.title = stem;
    figure.panels.push_back(std::move(panel));
  }
  if (figure.panels.size() > 4) figure.panel_height = 260;
  return figure;
}

Figure figure_from_result(const SimulationResult& result, const std::string& title) {
  std::vector<std::vector<double>> values(result.columns.size());
  for (std::size_t r = 0; r < result.rows(); ++r)
    for (std::size_t c = 0; c < result.columns.size(); ++c) values[c].push_back(result.at(r, c));
  return figure_from_columns(result.columns, values, title);
}

}  // namespace aeroblocks::plot
