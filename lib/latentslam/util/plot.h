// Figures for people: a Figure of fixed pixel size holding Axes (pixel rectangles with data
// limits, ticks, labels, a legend), drawn with OpenCV's Hershey fonts and saved as PNG. One
// module so that every figure of the project gets readable ticks, unclipped titles and legends
// that do not hide the data, instead of each figure hand-placing its own text.
//
// Drawing is deferred: Axes record what to draw and everything is rendered in Figure::Save, so
// automatic limits and the legend's place can depend on all the data.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cv {
class Mat;  // only the renderer sees OpenCV
}

namespace lslam::plot {

struct Color {
  uint8_t r = 0, g = 0, b = 0;
};
inline constexpr Color kBlack{0, 0, 0}, kGray{150, 150, 150}, kBlue{31, 119, 180}, kOrange{255, 127, 14},
    kGreen{44, 160, 44}, kRed{214, 39, 40}, kPurple{148, 103, 189}, kBrown{140, 86, 75};
// Distinct colours for series 0, 1, 2, ... (repeats after 6).
Color Palette(size_t i);

// A data point. A NaN point in a Line breaks the line there (e.g. at an odometry reset).
struct Point {
  double x = 0, y = 0;
};
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};
enum class Marker { kDot, kCircle, kSquare, kTriangle, kCross };

// Ticks at multiples of 1, 2 or 5 x 10^k inside [lo, hi], at most `max_ticks` of them.
std::vector<double> NiceTicks(double lo, double hi, int max_ticks = 7);
// A tick label for a tick `step` apart from its neighbours: never an exponent; "41k" style
// once steps are thousands, otherwise just as many decimals as the step needs.
std::string TickLabel(double value, double step);
// A scale bar for a map `visible_m` metres wide: the longest 1, 2 or 5 x 10^k metres that
// takes at most a quarter of the width (so 1, 2, 5 or 10 m for a lab).
double ScaleBarLength(double visible_m);
// The data area of an axes in `cell` leaving room for the title, tick labels and axis labels.
PixelRect DataArea(PixelRect cell);

class Axes {
 public:
  struct Limits {
    double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  };
  // `area` is the data rectangle in figure pixels; text goes around it.
  explicit Axes(PixelRect area) : area_(area) {}

  // Without limits, the axes fit the data (rounded out to ticks, or padded for equal aspect).
  Axes& SetLimits(double x0, double x1, double y0, double y1);
  Axes& SetTitle(std::string title) { return title_ = std::move(title), *this; }
  Axes& SetXLabel(std::string label) { return xlabel_ = std::move(label), *this; }
  Axes& SetYLabel(std::string label) { return ylabel_ = std::move(label), *this; }
  Axes& SetGrid(bool on) { return grid_ = on, *this; }
  Axes& SetTicks(bool on) { return ticks_ = on, *this; }
  // Metres: one metre is as long on x as on y (the limits grow to fill the area), with a scale bar.
  Axes& SetEqualAspect(bool on) { return equal_aspect_ = on, *this; }
  // The legend (and the scale bar) right of the data area instead of in its emptiest corner
  // (leave room for them).
  Axes& SetLegendOutside(bool on) { return legend_outside_ = on, *this; }

  // Items with a non-empty label get a legend entry; an item with no points but a label is a
  // legend-only entry (e.g. explaining a marker used by several series).
  void Line(const std::vector<Point>& points, Color color, int width = 2, std::string label = "");
  void Line(const std::vector<double>& xs, const std::vector<double>& ys, Color color, int width = 2,
            std::string label = "");
  void Markers(const std::vector<Point>& points, Color color, Marker shape, int radius = 4, std::string label = "");
  void Segments(const std::vector<std::pair<Point, Point>>& segments, Color color, int width = 1,
                std::string label = "");
  // A rectangle from corner `lo` to `hi`: outlined `width` pixels, or filled with width < 0.
  void Box(Point lo, Point hi, Color color, int width = 1, std::string label = "");

  // The limits as drawn, and data -> figure pixel (y up) under them.
  Limits Resolved() const;
  Point ToPixel(Point p) const { return ToPixel(Resolved(), p); }

 private:
  friend class Figure;
  enum class Kind { kLine, kMarkers, kSegments, kBox };
  struct Item {
    Kind kind;
    std::vector<Point> points;  // segments: consecutive pairs; box: lo, hi
    Color color;
    int width;
    Marker marker;
    std::string label;
  };
  Point ToPixel(const Limits& l, Point p) const;
  void Render(cv::Mat& bgr) const;
  void DrawFrame(cv::Mat& bgr, const Limits& l) const;
  void DrawItems(cv::Mat& bgr, const Limits& l) const;
  void DrawLegend(cv::Mat& bgr, const Limits& l) const;
  void DrawScaleBar(cv::Mat& bgr, const Limits& l) const;

  PixelRect area_;
  bool fixed_ = false, grid_ = false, ticks_ = true, equal_aspect_ = false, legend_outside_ = false;
  Limits limits_;
  std::string title_, xlabel_, ylabel_;
  std::vector<Item> items_;
};

class Figure {
 public:
  Figure(int width, int height) : width_(width), height_(height) {}
  // The axes stay valid for the figure's life.
  Axes& AddAxes(PixelRect area);
  // Across the top, shrunk to fit the width rather than clipped.
  void SetTitle(std::string title) { title_ = std::move(title); }
  // A line of small text along the bottom (several stack upwards).
  void AddNote(std::string note) { notes_.push_back(std::move(note)); }
  // Renders and writes the PNG atomically; throws std::runtime_error on failure.
  void Save(const std::filesystem::path& png) const;

 private:
  int width_, height_;
  std::string title_;
  std::vector<std::string> notes_;
  std::vector<std::unique_ptr<Axes>> axes_;
};

}  // namespace lslam::plot
