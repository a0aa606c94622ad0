#include "svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "wurster/analysis/errors.hpp"

namespace wurster::analysis::svg {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const char* colour(std::size_t i) {
  static const char* palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                  "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  return palette[i % 8];
}

Canvas::Canvas(double w, double h) : w_(w), h_(h) { rect(0, 0, w, h, "#ffffff"); }

void Canvas::text(double x, double y, const std::string& s, double size, const char* anchor,
                  double rotate, const char* fill) {
  body_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(size) +
           "\" font-family=\"sans-serif\" text-anchor=\"" + anchor + "\" fill=\"" + fill + "\"";
  if (rotate != 0.0) {
    body_ += " transform=\"rotate(" + num(rotate) + " " + num(x) + " " + num(y) + ")\"";
  }
  body_ += ">" + escape(s) + "</text>\n";
}

void Canvas::line(double x1, double y1, double x2, double y2, const char* stroke, double width,
                  const char* dash) {
  body_ += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" +
           num(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" + num(width) + "\"";
  if (dash) {
    body_ += std::string(" stroke-dasharray=\"") + dash + "\"";
  }
  body_ += "/>\n";
}

void Canvas::rect(double x, double y, double w, double h, const std::string& fill,
                  const char* stroke, double opacity) {
  body_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(w, 0.0)) +
           "\" height=\"" + num(std::max(h, 0.0)) + "\" fill=\"" + fill + "\" stroke=\"" + stroke +
           "\"";
  if (opacity < 1.0) {
    body_ += " fill-opacity=\"" + num(opacity) + "\"";
  }
  body_ += "/>\n";
}

void Canvas::polyline(const std::vector<double>& xy, const char* stroke, double width,
                      const char* dash) {
  body_ += "<polyline fill=\"none\" stroke=\"" + std::string(stroke) + "\" stroke-width=\"" +
           num(width) + "\"";
  if (dash) {
    body_ += std::string(" stroke-dasharray=\"") + dash + "\"";
  }
  body_ += " points=\"";
  for (std::size_t i = 0; i + 1 < xy.size(); i += 2) {
    body_ += num(xy[i]) + "," + num(xy[i + 1]) + " ";
  }
  body_ += "\"/>\n";
}

void Canvas::arrow(double x1, double y1, double x2, double y2, const char* stroke, double width) {
  line(x1, y1, x2, y2, stroke, width);
  const double dx = x2 - x1;
  const double dy = y2 - y1;
  const double len = std::hypot(dx, dy);
  if (len < 1e-9) {
    return;
  }
  const double head = std::min(4.0, 0.4 * len);
  const double ux = dx / len;
  const double uy = dy / len;
  body_ += "<polygon fill=\"" + std::string(stroke) + "\" points=\"" + num(x2) + "," + num(y2) +
           " " + num(x2 - head * ux - 0.5 * head * uy) + "," +
           num(y2 - head * uy + 0.5 * head * ux) + " " + num(x2 - head * ux + 0.5 * head * uy) +
           "," + num(y2 - head * uy - 0.5 * head * ux) + "\"/>\n";
}

std::string Canvas::str() const {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
         "width=\"" +
         num(w_) + "\" height=\"" + num(h_) + "\" viewBox=\"0 0 " + num(w_) + " " + num(h_) +
         "\">\n" + body_ + "</svg>\n";
}

void Canvas::save(const std::string& path) const {
  std::ofstream out(path);
  out << str();
  if (!out) {
    throw InputError(path + ": cannot write");
  }
}

std::vector<double> nice_ticks(double lo, double hi, int n) {
  std::vector<double> ticks;
  if (!(hi > lo) || n < 1) {
    return ticks;
  }
  const double raw = (hi - lo) / n;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
  // Half a step of slack: a tick exactly at the end is kept despite rounding.
  const double first = std::ceil(lo / step);
  for (int i = 0;; ++i) {
    const double t = (first + i) * step;
    if (t > hi + 1e-9 * step) {
      break;
    }
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void Axes::draw(Canvas& c, const std::string& xlabel, const std::string& ylabel,
                const std::string& title) const {
  c.rect(left, top, width, height, "none", "#444");
  for (double t : nice_ticks(xmin, xmax, 6)) {
    c.line(px(t), top + height, px(t), top + height + 4, "#444");
    c.text(px(t), top + height + 16, label(t), 10, "middle");
  }
  for (double t : nice_ticks(ymin, ymax, 5)) {
    c.line(left - 4, py(t), left, py(t), "#444");
    c.line(left, py(t), left + width, py(t), "#e5e5e5", 0.5);
    c.text(left - 6, py(t) + 3, label(t), 10, "end");
  }
  c.text(left + 0.5 * width, top + height + 32, xlabel, 11, "middle");
  c.text(left - 40, top + 0.5 * height, ylabel, 11, "middle", -90.0);
  c.text(left + 0.5 * width, top - 8, title, 13, "middle");
}

}  // namespace wurster::analysis::svg
