// The parts of plotting that need no Qt: ticks, labels, the palette, CSV tables.
#include "plot/plot.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "runtime/core/errors.h"
#include "runtime/core/params.h"

namespace aeroblocks::plot {

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    ticks.step = 1.0;
    if (std::isfinite(lo)) ticks.values.push_back(lo);
    return ticks;
  }
  target = std::max(target, 2);
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  // The smallest of 1, 2, 5, 10 (times the magnitude) not much below the raw step.
  double nice = 10.0;
  if (fraction <= 1.5) nice = 1.0;
  else if (fraction <= 3.0) nice = 2.0;
  else if (fraction <= 7.0) nice = 5.0;
  return ticks_at(lo, hi, nice * magnitude);
}

Ticks ticks_at(double lo, double hi, double step) {
  Ticks ticks;
  ticks.step = step;
  if (!(step > 0) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  // Integer multiples, so 0.30000000000000004 never appears: k * step with k an integer.
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last; k += 1.0) {
    const double v = k * step;
    ticks.values.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::pair<double, double> nice_limits(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
    // Constant data: centre it in an interval of a sensible size.
    const double half = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= half;
    hi += half;
  }
  const double step = nice_ticks(lo, hi, target).step;
  return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step};
}

std::string format_tick(double value, double step) {
  if (std::abs(value) < std::abs(step) * 1e-9) value = 0.0;
  const double magnitude = std::max(std::abs(value), std::abs(step));
  char buffer[64];
  if (magnitude >= 1e6 || (magnitude > 0 && magnitude < 1e-4)) {
    // Exponent form with enough mantissa digits to tell neighbouring ticks apart.
    const auto exponent_of = [](double v) { return static_cast<int>(std::floor(std::log10(std::abs(v)))); };
    const int digits = std::clamp(exponent_of(value != 0.0 ? value : step) - exponent_of(step), 0, 6);
    std::snprintf(buffer, sizeof buffer, "%.*e", digits, value);
    // 1.0e+06 -> 1.0e6: shorter and still unambiguous.
    std::string s = buffer;
    const auto e = s.find('e');
    if (e != std::string::npos) {
      std::string mantissa = s.substr(0, e);
      std::string exponent = s.substr(e + 1);
      const bool negative = exponent[0] == '-';
      exponent.erase(0, 1);
      exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
      s = mantissa + "e" + (negative ? "-" : "") + exponent;
    }
    return s;
  }
  const int decimals = std::clamp(-static_cast<int>(std::floor(std::log10(std::abs(step)) + 1e-9)), 0, 10);
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  std::string s = buffer;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // "-0.0"
  return s;
}

const std::vector<std::string>& palette() {
  // Okabe & Ito (2008), ordered so that the first colours differ most in print and for
  // colour-blind readers; yellow is left out (too pale on white).
  static const std::vector<std::string> colors = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                  "#E69F00", "#56B4E9", "#000000"};
  return colors;
}

#ifndef AEROBLOCKS_HAVE_QT
bool available() { return false; }
void render(const Figure&, const std::filesystem::path& path) {
  throw InputError(ErrorLocation{path.string(), "", ""},
                   "plotting needs Qt 6 (qt6-base-dev, qt6-svg-dev); aeroblocks was built without it");
}
#endif

const std::vector<double>& Table::column(const std::string& name, const std::string& file) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return values[i];
  }
  std::string known;
  for (const auto& c : columns) known += (known.empty() ? "" : ", ") + c;
  throw InputError(ErrorLocation{file, "", name},
                   "no such column" + did_you_mean(name, columns) + "; the columns are: " + known);
}

namespace {
std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) { cells.push_back(cell); cell.clear(); }
    else if (c != '\r') cell += c;
  }
  cells.push_back(cell);
  return cells;
}
}  // namespace

Table read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(ErrorLocation{path.string(), "", ""}, "cannot open the CSV file");
  Table table;
  std::string line;
  if (!std::getline(in, line)) throw InputError(ErrorLocation{path.string(), "", ""}, "empty CSV file: expected a header t,name1,...");
  table.columns = split_csv_line(line);
  table.values.assign(table.columns.size(), {});
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    const auto cells = split_csv_line(line);
    if (cells.size() != table.columns.size()) {
      throw InputError(ErrorLocation{path.string(), "", "line " + std::to_string(line_number)},
                       "has " + std::to_string(cells.size()) + " values, expected " +
                           std::to_string(table.columns.size()) + " (one per header column)");
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      // strtod accepts "nan" and "inf", which a failed run may have recorded.
      const char* begin = cells[i].c_str();
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end == begin) {
        throw InputError(ErrorLocation{path.string(), "", "line " + std::to_string(line_number)},
                         "column '" + table.columns[i] + "': expected a number, got '" + cells[i] + "'");
      }
      table.values[i].push_back(v);
    }
  }
  return table;
}

Figure figure_from_table(const Table& table, const std::vector<std::vector<std::string>>& groups,
                         const std::string& title, const std::string& file) {
  if (table.columns.size() < 2) {
    throw InputError(ErrorLocation{file, "", ""}, "the table has no signal columns to plot (header: t,name1,...)");
  }
  Figure figure;
  figure.title = title;
  const auto& x = table.values[0];
  figure.x_label = table.columns[0] == "t" ? "t [s]" : table.columns[0];
  for (const auto& group : groups) {
    Panel panel;
    for (const auto& name : group) {
      Series s;
      s.name = name;
      s.x = x;
      s.y = table.column(name, file);
      panel.series.push_back(std::move(s));
    }
    if (group.size() == 1) panel.y_label = group[0];  // several: the legend names them
    figure.panels.push_back(std::move(panel));
  }
  return figure;
}

Figure figure_from_table(const Table& table, const std::string& title, const std::string& file) {
  std::vector<std::vector<std::string>> groups;
  for (std::size_t i = 1; i < table.columns.size(); ++i) groups.push_back({table.columns[i]});
  return figure_from_table(table, groups, title, file);
}

void plot_csv(const std::filesystem::path& csv, const std::filesystem::path& out,
              const std::vector<std::string>& columns, const std::string& title) {
  const Table table = read_csv(csv);
  Figure figure;
  if (columns.empty()) {
    figure = figure_from_table(table, title, csv.string());
  } else {
    // "a+b" puts columns a and b in one panel.
    std::vector<std::vector<std::string>> groups;
    for (const auto& c : columns) {
      std::vector<std::string> group;
      std::stringstream parts(c);
      for (std::string part; std::getline(parts, part, '+');)
        if (!part.empty()) group.push_back(part);
      if (!group.empty()) groups.push_back(group);
    }
    figure = figure_from_table(table, groups, title, csv.string());
  }
  if (figure.title.empty()) figure.title = csv.stem().string();
  render(figure, out);
}

}  // namespace aeroblocks::plot
