// The module aeroblocks_qt_plot: rendering with Qt 6, one painting routine for both QImage
// (PNG) and QSvgGenerator (SVG), under the "offscreen" platform so that no display is needed.
// The library (plot/plot.cc) has checked the figure and the file name before calling it.
#include <QtCore/QBuffer>
#include <QtCore/QByteArray>
#include <QtGui/QFont>
#include <QtGui/QFontMetricsF>
#include <QtGui/QGuiApplication>
#include <QtGui/QImage>
#include <QtGui/QPainter>
#include <QtGui/QPainterPath>
#include <QtSvg/QSvgGenerator>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>

#include "plot/plot.h"

namespace aeroblocks::plot {

namespace {

// QPainter needs a QGuiApplication for fonts. Create one, once, on the offscreen platform,
// unless the host program already has one. It lives until the process exits.
// Qt's chatter about the environment (no XDG_RUNTIME_DIR, ...) is not for our users.
void quiet_qt_messages(QtMsgType type, const QMessageLogContext&, const QString& message) {
  if (type == QtFatalMsg || type == QtCriticalMsg) std::fprintf(stderr, "Qt: %s\n", qPrintable(message));
}

void ensure_gui_application() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (QCoreApplication::instance() != nullptr) return;
    qInstallMessageHandler(quiet_qt_messages);
    if (std::getenv("QT_QPA_PLATFORM") == nullptr) setenv("QT_QPA_PLATFORM", "offscreen", 0);
    static int argc = 3;
    static char arg0[] = "aeroblocks";
    static char arg1[] = "-platform";
    static char arg2[] = "offscreen";  // plotting never needs a window, whatever the environment says
    static char* argv[] = {arg0, arg1, arg2, nullptr};
    new QGuiApplication(argc, argv);  // intentionally never deleted
  });
}

// Painting is serialized: fonts and the application object are shared.
std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

QColor color_of(const std::string& hex, std::size_t index) {
  const std::string& name = hex.empty() ? palette()[index % palette().size()] : hex;
  QColor c(QString::fromStdString(name));
  return c.isValid() ? c : QColor(QString::fromStdString(palette()[index % palette().size()]));
}

const QColor kText(0x22, 0x22, 0x22);
const QColor kFrame(0x44, 0x44, 0x44);
const QColor kGrid(0xE3, 0xE3, 0xE3);
const QColor kMuted(0x55, 0x55, 0x55);

QFont font(double pixels, bool bold = false) {
  QFont f(QStringLiteral("DejaVu Sans"));
  f.setStyleHint(QFont::SansSerif);
  f.setPixelSize(static_cast<int>(std::lround(pixels)));
  f.setBold(bold);
  return f;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

// Where a panel's plot area is, and how its data maps onto it. The frame is drawn through
// the centres of the outermost pixel rows and columns, and the axis limits map exactly
// onto those centres.
struct Axes {
  QRectF area;  // whole pixels: left, top, width, height
  double x0, x1, y0, y1;
  double px(double x) const {
    return area.left() + 0.5 + (x - x0) / (x1 - x0) * (area.width() - 1.0);
  }
  double py(double y) const {
    return area.top() + 0.5 + (y1 - y) / (y1 - y0) * (area.height() - 1.0);
  }
};

struct LegendEntry {
  QString name;
  QColor color;
  double width;
};

// Keeps the look of a long series while drawing at most a few points per pixel column:
// per column, the first, lowest, highest and last points in their original order.
std::vector<QPolygonF> polylines(const Series& s, const Axes& axes) {
  std::vector<QPolygonF> lines;
  QPolygonF current;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  const bool decimate = n > static_cast<std::size_t>(4 * axes.area.width());
  // Far-off points are pulled in so the painter never sees huge coordinates; the clip
  // rectangle hides them anyway.
  const double limit_lo = axes.area.top() - 4 * axes.area.height();
  const double limit_hi = axes.area.bottom() + 4 * axes.area.height();
  struct Bucket {
    long column = std::numeric_limits<long>::min();
    QPointF first, low, high, last;
    std::size_t i_low = 0, i_high = 0;
  } bucket;
  auto flush_bucket = [&] {
    if (bucket.column == std::numeric_limits<long>::min()) return;
    current << bucket.first;
    if (bucket.i_low < bucket.i_high) current << bucket.low << bucket.high;
    else current << bucket.high << bucket.low;
    current << bucket.last;
    bucket.column = std::numeric_limits<long>::min();
  };
  auto end_line = [&] {
    flush_bucket();
    if (current.size() >= 1) lines.push_back(current);
    current.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
      end_line();
      continue;
    }
    const QPointF p(axes.px(s.x[i]), std::clamp(axes.py(s.y[i]), limit_lo, limit_hi));
    if (!decimate) {
      current << p;
      continue;
    }
    const long column = static_cast<long>(std::floor(p.x()));
    if (column != bucket.column) {
      flush_bucket();
      bucket.column = column;
      bucket.first = bucket.low = bucket.high = bucket.last = p;
      bucket.i_low = bucket.i_high = i;
    } else {
      bucket.last = p;
      if (p.y() > bucket.low.y()) { bucket.low = p; bucket.i_low = i; }   // screen y grows down
      if (p.y() < bucket.high.y()) { bucket.high = p; bucket.i_high = i; }
    }
  }
  end_line();
  return lines;
}

// Text and line sizes follow the figure width, so that a larger figure is not a
// smaller-looking one, but never shrink below legibility.
double text_scale(const Figure& figure) { return std::clamp(figure.width / 1200.0, 0.85, 4.0); }

void paint(QPainter& painter, const Figure& figure, bool raster) {
  const double scale = text_scale(figure);
  const QFont title_font = font(21 * scale, true);
  const QFont panel_font = font(16 * scale, true);
  const QFont label_font = font(15 * scale);
  const QFont tick_font = font(13.5 * scale);
  const QFont legend_font = font(14 * scale);
  const QFontMetricsF title_m(title_font), panel_m(panel_font), label_m(label_font),
      tick_m(tick_font), legend_m(legend_font);
  const double pad = 14 * scale;

  // Shared x limits.
  Range xr;
  for (const auto& panel : figure.panels)
    for (const auto& s : panel.series)
      for (double x : s.x) xr.add(x);
  double x0 = figure.x_min.value_or(xr.empty() ? 0.0 : xr.lo);
  double x1 = figure.x_max.value_or(xr.empty() ? 1.0 : xr.hi);
  if (!(x1 > x0)) std::tie(x0, x1) = nice_limits(x0, x1);
  const Ticks x_ticks = nice_ticks(x0, x1, std::max(4, static_cast<int>(figure.width / 130)));

  // Per-panel y limits and ticks, then the widest tick label decides the left margin.
  struct PanelAxes {
    double y0, y1;
    Ticks ticks;
  };
  std::vector<PanelAxes> panel_axes;
  double widest_tick = 0;
  for (const auto& panel : figure.panels) {
    Range yr;
    for (const auto& s : panel.series)
      for (std::size_t i = 0; i < s.y.size(); ++i)
        if (std::isfinite(s.x[i]) && s.x[i] >= x0 && s.x[i] <= x1) yr.add(s.y[i]);
    double y0, y1;
    if (yr.empty()) std::tie(y0, y1) = std::pair(0.0, 1.0);
    else std::tie(y0, y1) = nice_limits(yr.lo, yr.hi, 5);
    // Ticks at the step the limits were widened to, so both ends carry a label.
    double step = nice_ticks(y0, y1, 5).step;
    if (!yr.empty() && yr.hi > yr.lo) step = nice_ticks(yr.lo, yr.hi, 5).step;
    if (panel.y_min || panel.y_max) {
      if (panel.y_min) y0 = *panel.y_min;
      if (panel.y_max) y1 = *panel.y_max;
      if (!(y1 > y0)) std::tie(y0, y1) = nice_limits(y0, y1, 5);
      step = nice_ticks(y0, y1, 5).step;
    }
    PanelAxes a{y0, y1, ticks_at(y0, y1, step)};
    for (double v : a.ticks.values)
      widest_tick = std::max(widest_tick, tick_m.horizontalAdvance(QString::fromStdString(format_tick(v, a.ticks.step))));
    panel_axes.push_back(a);
  }
  bool any_y_label = false;
  for (const auto& panel : figure.panels) any_y_label |= !panel.y_label.empty();

  const double W = figure.width;
  const double top = pad + (figure.title.empty() ? 0.0 : title_m.height() + 0.6 * pad);
  const double left = std::round(pad + (any_y_label ? label_m.height() + 0.6 * pad : 0.0) + widest_tick + 0.8 * pad);
  const double right = std::round(W - 1.8 * pad);
  const double plot_w = right - left;

  if (raster) painter.setRenderHint(QPainter::Antialiasing, true);
  painter.setRenderHint(QPainter::TextAntialiasing, true);

  if (!figure.title.empty()) {
    painter.setFont(title_font);
    painter.setPen(kText);
    painter.drawText(QRectF(left, pad, plot_w, title_m.height()), Qt::AlignLeft | Qt::AlignVCenter,
                     QString::fromStdString(figure.title));
  }

  double y_cursor = top;
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const Panel& panel = figure.panels[p];
    const PanelAxes& pa = panel_axes[p];
    const bool last_panel = p + 1 == figure.panels.size();

    // Header: title on the left, legend entries to its right (wrapping onto more rows).
    std::vector<LegendEntry> legend;
    // One series named like its panel or its axis needs no legend.
    const bool show_legend = panel.series.size() > 1 ||
                             (panel.series.size() == 1 && panel.series[0].name != panel.title &&
                              panel.series[0].name != panel.y_label);
    if (show_legend) {
      for (std::size_t i = 0; i < panel.series.size(); ++i) {
        const QString name = QString::fromStdString(panel.series[i].name);
        legend.push_back({name, color_of(panel.series[i].color, i),
                          28 * scale + legend_m.horizontalAdvance(name) + 18 * scale});
      }
    }
    const double title_w = panel.title.empty() ? 0.0 : panel_m.horizontalAdvance(QString::fromStdString(panel.title)) + 24 * scale;
    const double row_h = std::max(panel_m.height(), legend_m.height()) + 0.4 * pad;
    std::vector<std::vector<const LegendEntry*>> rows(1);
    double row_used = 0, first_row_room = plot_w - title_w;
    for (const auto& e : legend) {
      const double room = rows.size() == 1 ? first_row_room : plot_w;
      if (row_used + e.width > room && !rows.back().empty()) {
        rows.emplace_back();
        row_used = 0;
      } else if (row_used + e.width > room && rows.size() == 1 && title_w > 0) {
        rows.emplace_back();  // the first entry does not fit beside the title
        row_used = 0;
      }
      rows.back().push_back(&e);
      row_used += e.width;
    }
    const bool header_empty = panel.title.empty() && legend.empty();
    const double header_h = header_empty ? 0.0 : row_h * static_cast<double>(rows.size());

    if (!panel.title.empty()) {
      painter.setFont(panel_font);
      painter.setPen(kText);
      painter.drawText(QRectF(left, y_cursor, plot_w, row_h), Qt::AlignLeft | Qt::AlignVCenter,
                       QString::fromStdString(panel.title));
    }
    painter.setFont(legend_font);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      double row_w = 0;
      for (const auto* e : rows[r]) row_w += e->width;
      double x = right - row_w + 18 * scale;  // right-aligned; the last entry's gap trails
      const double yc = y_cursor + (r + 0.5) * row_h;
      for (const auto* e : rows[r]) {
        QPen pen(e->color, 2.6 * scale);
        pen.setCapStyle(Qt::FlatCap);
        painter.setPen(pen);
        painter.drawLine(QPointF(x, yc), QPointF(x + 22 * scale, yc));
        painter.setPen(kText);
        painter.drawText(QRectF(x + 28 * scale, yc - row_h / 2, e->width, row_h), Qt::AlignLeft | Qt::AlignVCenter, e->name);
        x += e->width;
      }
    }

    const double panel_gap = last_panel ? 0.0 : 1.2 * pad;
    double area_top = std::round(y_cursor + header_h + (header_empty ? 0.0 : 0.2 * pad));
    double area_bottom = std::round(top + (p + 1) * static_cast<double>(figure.panel_height) - panel_gap);
    if (area_bottom - area_top < 40) area_bottom = area_top + 40;
    Axes axes{QRectF(left, area_top, plot_w, area_bottom - area_top), x0, x1, pa.y0, pa.y1};

    // Grid.
    painter.setRenderHint(QPainter::Antialiasing, false);  // crisp one-pixel lines
    painter.setPen(QPen(kGrid, 1.0));
    for (double v : x_ticks.values) {
      const double x = std::floor(axes.px(v));
      painter.drawLine(QPointF(x, area_top + 1), QPointF(x, area_bottom - 2));
    }
    for (double v : pa.ticks.values) {
      const double y = std::floor(axes.py(v));
      painter.drawLine(QPointF(left + 1, y), QPointF(right - 2, y));
    }
    if (pa.y0 < 0 && pa.y1 > 0) {  // the zero line, a shade darker than the grid
      painter.setPen(QPen(QColor(0xC4, 0xC4, 0xC4), 1.0));
      const double y = std::floor(axes.py(0.0));
      painter.drawLine(QPointF(left + 1, y), QPointF(right - 2, y));
    }

    // Series, clipped to the plot area.
    painter.save();
    painter.setClipRect(axes.area);
    painter.setRenderHint(QPainter::Antialiasing, raster);
    for (std::size_t i = 0; i < panel.series.size(); ++i) {
      QPen pen(color_of(panel.series[i].color, i), 2.0 * scale);
      pen.setJoinStyle(Qt::RoundJoin);
      pen.setCapStyle(Qt::RoundCap);
      painter.setPen(pen);
      for (const auto& line : polylines(panel.series[i], axes)) {
        if (line.size() == 1) painter.drawPoint(line.front());
        else painter.drawPolyline(line);
      }
    }
    painter.restore();

    // Frame and ticks.
    painter.setRenderHint(QPainter::Antialiasing, false);
    painter.setPen(QPen(kFrame, 1.0));
    painter.setBrush(Qt::NoBrush);
    painter.drawRect(QRectF(left, area_top, plot_w - 1, area_bottom - area_top - 1));
    const double tick_len = 5 * scale;
    painter.setFont(tick_font);
    for (double v : pa.ticks.values) {
      const double y = std::floor(axes.py(v));
      painter.setPen(QPen(kFrame, 1.0));
      painter.drawLine(QPointF(left - tick_len, y), QPointF(left - 1, y));
      painter.setPen(kMuted);
      painter.drawText(QRectF(0, y - tick_m.height(), left - tick_len - 0.35 * pad, 2 * tick_m.height()),
                       Qt::AlignRight | Qt::AlignVCenter, QString::fromStdString(format_tick(v, pa.ticks.step)));
    }
    for (double v : x_ticks.values) {
      const double x = std::floor(axes.px(v));
      painter.setPen(QPen(kFrame, 1.0));
      painter.drawLine(QPointF(x, area_bottom), QPointF(x, area_bottom + tick_len - 1));
      if (last_panel) {
        painter.setPen(kMuted);
        const double w = 140 * scale;
        painter.drawText(QRectF(x - w / 2, area_bottom + tick_len + 0.2 * pad, w, tick_m.height()),
                         Qt::AlignHCenter | Qt::AlignTop, QString::fromStdString(format_tick(v, x_ticks.step)));
      }
    }
    painter.setRenderHint(QPainter::Antialiasing, raster);

    // The y label, rotated, centred on the plot area.
    if (!panel.y_label.empty()) {
      painter.save();
      painter.setFont(label_font);
      painter.setPen(kText);
      const double cx = pad + label_m.height() / 2;
      const double cy = (area_top + area_bottom) / 2;
      painter.translate(cx, cy);
      painter.rotate(-90);
      const double h = area_bottom - area_top;
      painter.drawText(QRectF(-h / 2 - 60 * scale, -label_m.height() / 2, h + 120 * scale, label_m.height()),
                       Qt::AlignCenter, QString::fromStdString(panel.y_label));
      painter.restore();
    }

    if (last_panel && !figure.x_label.empty()) {
      painter.setFont(label_font);
      painter.setPen(kText);
      const double y = area_bottom + tick_len + 0.2 * pad + tick_m.height() + 0.4 * pad;
      painter.drawText(QRectF(left, y, plot_w, label_m.height()), Qt::AlignHCenter | Qt::AlignTop,
                       QString::fromStdString(figure.x_label));
    }
    y_cursor = top + (p + 1) * static_cast<double>(figure.panel_height);
  }
}

// The image height: title, panels, then room for the x tick labels and the x label.
int figure_height(const Figure& figure) {
  const double scale = text_scale(figure);
  const double pad = 14 * scale;
  const QFontMetricsF title_m(font(21 * scale, true)), label_m(font(15 * scale)), tick_m(font(13.5 * scale));
  const double top = pad + (figure.title.empty() ? 0.0 : title_m.height() + 0.6 * pad);
  const double bottom = 5 * scale + 0.2 * pad + tick_m.height() + 0.4 * pad +
                        (figure.x_label.empty() ? 0.0 : label_m.height()) + pad;
  return static_cast<int>(std::ceil(top + figure.panels.size() * static_cast<double>(figure.panel_height) + bottom));
}

}  // namespace

bool render_file(const Figure& figure, const std::string& file, bool svg_format, std::string* error) {
  std::lock_guard lock(render_mutex());
  ensure_gui_application();
  const int height = figure_height(figure);
  const QString qpath = QString::fromStdString(file);
  if (!svg_format) {
    QImage image(figure.width, height, QImage::Format_ARGB32_Premultiplied);
    image.fill(Qt::white);
    {
      QPainter painter(&image);
      paint(painter, figure, true);
    }
    if (!image.save(qpath, "PNG")) return *error = "cannot write the PNG file", false;
    return true;
  }
  // SVG: rendered into memory first so that a failed write leaves no partial file.
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  QSvgGenerator svg;
  svg.setOutputDevice(&buffer);
  svg.setSize(QSize(figure.width, height));
  svg.setViewBox(QRect(0, 0, figure.width, height));
  svg.setResolution(96);
  svg.setTitle(QString::fromStdString(figure.title.empty() ? std::filesystem::path(file).stem().string() : figure.title));
  svg.setDescription(QStringLiteral("aeroblocks plot"));
  {
    QPainter painter(&svg);
    painter.fillRect(QRect(0, 0, figure.width, height), Qt::white);
    paint(painter, figure, false);
  }
  buffer.close();
  FILE* out = std::fopen(file.c_str(), "wb");
  if (!out) return *error = "cannot write the SVG file", false;
  const bool ok = std::fwrite(bytes.constData(), 1, bytes.size(), out) == static_cast<std::size_t>(bytes.size());
  if (std::fclose(out) != 0 || !ok) return *error = "cannot write the SVG file", false;
  return true;
}

}  // namespace aeroblocks::plot

extern "C" bool aeroblocks_render_figure(const aeroblocks::plot::Figure* figure, const char* file, bool svg_format,
                                         std::string* error) {
  // Nothing is thrown across dlopen: failures come back in error.
  try {
    return aeroblocks::plot::render_file(*figure, file, svg_format, error);
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown exception";
  }
  return false;
}
