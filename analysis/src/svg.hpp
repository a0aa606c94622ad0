#pragma once
// Minimal hand-written SVG: a canvas, axes with nice ticks, and the marks the report
// plots use. Internal to wurster_analysis.

#include <string>
#include <vector>

namespace wurster::analysis::svg {

/// Escapes &, <, >, " for SVG/HTML text.
std::string escape(const std::string& s);

/// Colour of series i (a fixed palette, cycled).
const char* colour(std::size_t i);

/// An SVG document under construction.
class Canvas {
 public:
  /// Starts a document of w x h pixels with a white background.
  Canvas(double w, double h);
  /// Adds text; anchor is start, middle or end; rotate in degrees.
  void text(double x, double y, const std::string& s, double size = 12,
            const char* anchor = "start", double rotate = 0.0, const char* fill = "#222");
  /// Adds a line segment.
  void line(double x1, double y1, double x2, double y2, const char* stroke, double width = 1.0,
            const char* dash = nullptr);
  /// Adds a rectangle.
  void rect(double x, double y, double w, double h, const std::string& fill,
            const char* stroke = "none", double opacity = 1.0);
  /// Adds an open polyline through (x, y) pixel points, optionally dashed ("4,3").
  void polyline(const std::vector<double>& xy, const char* stroke, double width = 1.5,
                const char* dash = nullptr);
  /// Adds an arrow from (x1, y1) to (x2, y2).
  void arrow(double x1, double y1, double x2, double y2, const char* stroke, double width = 1.0);
  /// The finished document.
  [[nodiscard]] std::string str() const;
  /// Writes the document; throws InputError if the file cannot be written.
  void save(const std::string& path) const;

 private:
  double w_;
  double h_;
  std::string body_;
};

/// Data-to-pixel mapping of one plot panel, drawn with ticks and labels.
struct Axes {
  double left = 0.0;    ///< panel x in pixels
  double top = 0.0;     ///< panel y in pixels
  double width = 0.0;   ///< pixels
  double height = 0.0;  ///< pixels
  double xmin = 0.0;    ///< data range
  double xmax = 1.0;    ///< data range
  double ymin = 0.0;    ///< data range
  double ymax = 1.0;    ///< data range
  /// Pixel x of data x.
  [[nodiscard]] double px(double x) const { return left + (x - xmin) / (xmax - xmin) * width; }
  /// Pixel y of data y.
  [[nodiscard]] double py(double y) const {
    return top + height - (y - ymin) / (ymax - ymin) * height;
  }
  /// Draws the frame, ticks, axis labels and title.
  void draw(Canvas& c, const std::string& xlabel, const std::string& ylabel,
            const std::string& title) const;
};

/// About n round tick values covering [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int n);

/// Formats a number compactly for labels.
std::string label(double v);

}  // namespace wurster::analysis::svg
