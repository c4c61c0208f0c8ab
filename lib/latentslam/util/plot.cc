#include "latentslam/util/plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "latentslam/util/png_file.h"

namespace lslam::plot {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFont = 0.42, kLabelFont = 0.5, kTitleFont = 0.6;
constexpr double kInf = std::numeric_limits<double>::infinity();

cv::Scalar Bgr(Color c) { return {double(c.b), double(c.g), double(c.r)}; }
cv::Point Px(Point p) { return {int(std::lround(p.x)), int(std::lround(p.y))}; }
bool Finite(Point p) { return std::isfinite(p.x) && std::isfinite(p.y); }

// The 1, 2 or 5 x 10^k step that gives at most max_ticks ticks over `span`.
double NiceStep(double span, int max_ticks) {
  const double raw = span / std::max(1, max_ticks - 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw * (1 - 1e-9)) return m * p;
  }
  return 10 * p;
}

// `text` with its vertical centre at p.y; align -1 left of p, 0 centred, 1 right. Text wider
// than max_width is drawn smaller rather than clipped.
void Text(cv::Mat& img, const std::string& text, cv::Point p, double scale, Color c, int align, int max_width = 0) {
  cv::Size size = cv::getTextSize(text, kFont, scale, 1, nullptr);
  if (max_width > 0 && size.width > max_width) {
    scale *= double(max_width) / size.width;
    size = cv::getTextSize(text, kFont, scale, 1, nullptr);
  }
  const int x = align < 0 ? p.x : align == 0 ? p.x - size.width / 2 : p.x - size.width;
  cv::putText(img, text, {x, p.y + size.height / 2}, kFont, scale, Bgr(c), 1, cv::LINE_AA);
}

// Hershey text cannot rotate: draw it flat on a white patch and turn the patch (for y labels).
void VerticalText(cv::Mat& img, const std::string& text, cv::Point centre) {
  const cv::Size size = cv::getTextSize(text, kFont, kLabelFont, 1, nullptr);
  cv::Mat flat(size.height + 8, size.width + 4, CV_8UC3, cv::Scalar::all(255)), turned;
  Text(flat, text, {2, flat.rows / 2}, kLabelFont, kBlack, -1);
  cv::rotate(flat, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect r(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols, turned.rows);
  if ((r & cv::Rect(0, 0, img.cols, img.rows)) == r) turned.copyTo(img(r));
}

void DrawMarker(cv::Mat& img, cv::Point p, Marker m, int r, Color color) {
  const cv::Scalar c = Bgr(color);
  switch (m) {
    case Marker::kDot:
      cv::circle(img, p, r, c, cv::FILLED, cv::LINE_AA);
      break;
    case Marker::kCircle:
      cv::circle(img, p, r, c, 2, cv::LINE_AA);
      break;
    case Marker::kSquare:
      cv::rectangle(img, p - cv::Point(r, r), p + cv::Point(r, r), c, 2, cv::LINE_AA);
      break;
    case Marker::kTriangle: {
      const std::vector<cv::Point> tri = {p + cv::Point(0, -r - 1), p + cv::Point(r + 1, r), p + cv::Point(-r - 1, r)};
      cv::polylines(img, tri, true, c, 2, cv::LINE_AA);
      break;
    }
    case Marker::kCross:
      cv::line(img, p + cv::Point(-r, -r), p + cv::Point(r, r), c, 2, cv::LINE_AA);
      cv::line(img, p + cv::Point(-r, r), p + cv::Point(r, -r), c, 2, cv::LINE_AA);
      break;
  }
}

}  // namespace

Color Palette(size_t i) {
  static constexpr Color kColors[] = {kBlue, kOrange, kGreen, kRed, kPurple, kBrown};
  return kColors[i % 6];
}

std::vector<double> NiceTicks(double lo, double hi, int max_ticks) {
  if (!(hi > lo)) return {lo};
  const double step = NiceStep(hi - lo, max_ticks);
  std::vector<double> ticks;
  // Integer multiples of the step, so 0.6 is 3 * 0.2 and never an accumulated 0.6000001.
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; ++k) ticks.push_back(k * step);
  return ticks;
}

std::string TickLabel(double value, double step) {
  if (std::abs(value) < std::abs(step) * 1e-6) return "0";  // also no "-0"
  double div = 1;
  const char* suffix = "";
  if (step >= 1e6)
    div = 1e6, suffix = "M";
  else if (step >= 1e3)
    div = 1e3, suffix = "k";
  const int decimals = std::max(0, int(std::ceil(-std::log10(step / div) - 1e-9)));
  return cv::format("%.*f%s", decimals, value / div, suffix);
}

double ScaleBarLength(double visible_m) {
  const double target = visible_m / 4;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (const double m : {5.0, 2.0}) {
    if (m * p <= target * (1 + 1e-9)) return m * p;
  }
  return p;
}

PixelRect DataArea(PixelRect c) { return {c.x + 66, c.y + 30, c.width - 66 - 16, c.height - 30 - 48}; }

Axes& Axes::SetLimits(double x0, double x1, double y0, double y1) {
  limits_ = {x0, x1, y0, y1};
  fixed_ = true;
  return *this;
}

void Axes::Line(const std::vector<Point>& points, Color color, int width, std::string label) {
  items_.push_back({Kind::kLine, points, color, width, Marker::kDot, std::move(label)});
}

void Axes::Line(const std::vector<double>& xs, const std::vector<double>& ys, Color color, int width,
                std::string label) {
  std::vector<Point> points;
  for (size_t i = 0; i < std::min(xs.size(), ys.size()); ++i) points.push_back({xs[i], ys[i]});
  Line(points, color, width, std::move(label));
}

void Axes::Markers(const std::vector<Point>& points, Color color, Marker shape, int radius, std::string label) {
  items_.push_back({Kind::kMarkers, points, color, radius, shape, std::move(label)});
}

void Axes::Segments(const std::vector<std::pair<Point, Point>>& segments, Color color, int width, std::string label) {
  std::vector<Point> points;
  for (const auto& [a, b] : segments) points.push_back(a), points.push_back(b);
  items_.push_back({Kind::kSegments, points, color, width, Marker::kDot, std::move(label)});
}

void Axes::Box(Point lo, Point hi, Color color, int width, std::string label) {
  items_.push_back({Kind::kBox, {lo, hi}, color, width, Marker::kSquare, std::move(label)});
}

Axes::Limits Axes::Resolved() const {
  Limits l = limits_;
  if (!fixed_) {
    l = {kInf, -kInf, kInf, -kInf};
    for (const Item& item : items_) {
      for (const Point& p : item.points) {
        if (Finite(p)) l = {std::min(l.x0, p.x), std::max(l.x1, p.x), std::min(l.y0, p.y), std::max(l.y1, p.y)};
      }
    }
    if (l.x0 > l.x1) l = {0, 1, 0, 1};
    // Degenerate data (one point, a flat curve) still gets a range to draw in.
    const auto widen = [](double& lo, double& hi) {
      const double pad = hi > lo ? 0.0 : std::max(0.5, std::abs(lo) * 0.1);
      lo -= pad, hi += pad;
    };
    widen(l.x0, l.x1), widen(l.y0, l.y1);
    if (equal_aspect_) {  // a margin so tracks do not run along the frame
      const double pad = 0.05 * std::max(l.x1 - l.x0, l.y1 - l.y0);
      l = {l.x0 - pad, l.x1 + pad, l.y0 - pad, l.y1 + pad};
    } else {  // out to the nearest ticks, so the frame starts and ends on a labelled value
      const auto round_out = [](double& lo, double& hi) {
        const double step = NiceStep(hi - lo, 7);
        lo = std::floor(lo / step + 1e-9) * step, hi = std::ceil(hi / step - 1e-9) * step;
      };
      round_out(l.x0, l.x1), round_out(l.y0, l.y1);
    }
  }
  if (equal_aspect_) {  // grow the axis that is short for the area's shape
    const double per_px = std::max((l.x1 - l.x0) / area_.width, (l.y1 - l.y0) / area_.height);
    const double cx = 0.5 * (l.x0 + l.x1), cy = 0.5 * (l.y0 + l.y1);
    const double hx = 0.5 * per_px * area_.width, hy = 0.5 * per_px * area_.height;
    l = {cx - hx, cx + hx, cy - hy, cy + hy};
  }
  return l;
}

Point Axes::ToPixel(const Limits& l, Point p) const {
  return {area_.x + (p.x - l.x0) / (l.x1 - l.x0) * area_.width,
          area_.y + area_.height - (p.y - l.y0) / (l.y1 - l.y0) * area_.height};
}

void Axes::DrawFrame(cv::Mat& img, const Limits& l) const {
  const cv::Rect r(area_.x, area_.y, area_.width, area_.height);
  const double x_step = NiceStep(l.x1 - l.x0, 7), y_step = NiceStep(l.y1 - l.y0, 7);
  const int bottom = r.y + r.height, right = r.x + r.width;
  if (ticks_ || grid_) {
    for (const double x : NiceTicks(l.x0, l.x1)) {
      const int px = int(std::lround(ToPixel(l, {x, l.y0}).x));
      if (grid_) cv::line(img, {px, r.y}, {px, bottom}, cv::Scalar::all(228), 1);
      if (!ticks_) continue;
      cv::line(img, {px, bottom}, {px, bottom + 5}, Bgr(kBlack), 1);
      Text(img, TickLabel(x, x_step), {px, bottom + 15}, kTickFont, kBlack, 0);
    }
    for (const double y : NiceTicks(l.y0, l.y1)) {
      const int py = int(std::lround(ToPixel(l, {l.x0, y}).y));
      if (grid_) cv::line(img, {r.x, py}, {right, py}, cv::Scalar::all(228), 1);
      if (!ticks_) continue;
      cv::line(img, {r.x - 5, py}, {r.x, py}, Bgr(kBlack), 1);
      Text(img, TickLabel(y, y_step), {r.x - 8, py}, kTickFont, kBlack, 1);
    }
  }
  if (!xlabel_.empty()) Text(img, xlabel_, {r.x + r.width / 2, bottom + (ticks_ ? 36 : 14)}, kLabelFont, kBlack, 0);
  if (!ylabel_.empty()) VerticalText(img, ylabel_, {r.x - (ticks_ ? 52 : 14), r.y + r.height / 2});
  if (!title_.empty()) Text(img, title_, {r.x + r.width / 2, r.y - 14}, kLabelFont, kBlack, 0, r.width);
}

void Axes::DrawItems(cv::Mat& img, const Limits& l) const {
  // Into a view of the data area only, so data outside the limits is clipped at the frame.
  cv::Mat view = img(cv::Rect(area_.x, area_.y, area_.width, area_.height));
  const auto at = [&](Point p) { return Px(ToPixel(l, p)) - cv::Point(area_.x, area_.y); };
  for (const Item& it : items_) {
    const cv::Scalar c = Bgr(it.color);
    const auto& pts = it.points;
    if (it.kind == Kind::kBox) cv::rectangle(view, at(pts[0]), at(pts[1]), c, it.width < 0 ? cv::FILLED : it.width);
    if (it.kind == Kind::kSegments) {
      for (size_t i = 0; i + 1 < pts.size(); i += 2)
        cv::line(view, at(pts[i]), at(pts[i + 1]), c, it.width, cv::LINE_AA);
    }
    if (it.kind == Kind::kMarkers) {
      for (const Point& p : pts) {
        if (Finite(p)) DrawMarker(view, at(p), it.marker, it.width, it.color);
      }
    }
    if (it.kind != Kind::kLine) continue;
    for (size_t i = 1; i < pts.size(); ++i) {
      if (Finite(pts[i - 1]) && Finite(pts[i])) cv::line(view, at(pts[i - 1]), at(pts[i]), c, it.width, cv::LINE_AA);
    }
    if (pts.size() == 1 && Finite(pts[0])) cv::circle(view, at(pts[0]), it.width + 2, c, cv::FILLED, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Rect(area_.x, area_.y, area_.width, area_.height), cv::Scalar::all(90), 1);
}

void Axes::DrawLegend(cv::Mat& img, const Limits& l) const {
  std::vector<const Item*> entries;
  int text_w = 0;
  for (const Item& it : items_) {
    if (it.label.empty()) continue;
    entries.push_back(&it);
    text_w = std::max(text_w, cv::getTextSize(it.label, kFont, kTickFont, 1, nullptr).width);
  }
  if (entries.empty()) return;
  const cv::Size box(text_w + 44, 18 * int(entries.size()) + 8);
  const cv::Rect area(area_.x, area_.y, area_.width, area_.height);
  // Candidate places: outside on the right, or the data area's corners (top first; bottom-left
  // is the scale bar's), scored by how much of the drawing each would cover.
  std::vector<cv::Point> corners = {{area.x + area.width + 10, area.y}};
  if (!legend_outside_) {
    corners = {{area.br().x - box.width - 8, area.y + 8},
               {area.x + 8, area.y + 8},
               {area.br().x - box.width - 8, area.br().y - box.height - 8}};
    if (!equal_aspect_) corners.push_back({area.x + 8, area.br().y - box.height - 8});
  }
  std::vector<int> covered(corners.size(), 0);
  for (const Item& it : items_) {
    for (size_t i = 0; i < it.points.size(); ++i) {
      // Sample along lines so that a long line through a corner counts, not only its vertices.
      const bool joined = it.kind == Kind::kLine && i > 0;
      if (!Finite(it.points[i]) || (joined && !Finite(it.points[i - 1]))) continue;
      const Point a = ToPixel(l, it.points[joined ? i - 1 : i]), b = ToPixel(l, it.points[i]);
      const int n = joined ? std::max(1, int(std::hypot(b.x - a.x, b.y - a.y) / 4)) : 1;
      for (int s = 1; s <= n; ++s) {
        const cv::Point p = Px({a.x + (b.x - a.x) * s / n, a.y + (b.y - a.y) * s / n});
        for (size_t k = 0; k < corners.size(); ++k) covered[k] += cv::Rect(corners[k], box).contains(p);
      }
    }
  }
  const cv::Point o = corners[size_t(std::min_element(covered.begin(), covered.end()) - covered.begin())];
  cv::rectangle(img, cv::Rect(o, box), cv::Scalar::all(255), cv::FILLED);
  cv::rectangle(img, cv::Rect(o, box), cv::Scalar::all(170), 1);
  for (size_t k = 0; k < entries.size(); ++k) {
    const Item& it = *entries[k];
    const cv::Point mid = o + cv::Point(18, 13 + 18 * int(k));
    if (it.kind == Kind::kMarkers) DrawMarker(img, mid, it.marker, std::min(it.width, 6), it.color);
    if (it.kind == Kind::kBox) {
      cv::rectangle(img, mid - cv::Point(9, 5), mid + cv::Point(9, 5), Bgr(it.color), it.width < 0 ? cv::FILLED : 2);
    }
    if (it.kind == Kind::kLine || it.kind == Kind::kSegments) {
      cv::line(img, mid - cv::Point(12, 0), mid + cv::Point(12, 0), Bgr(it.color), std::max(2, it.width), cv::LINE_AA);
    }
    Text(img, it.label, mid + cv::Point(20, 0), kTickFont, kBlack, -1);
  }
}

void Axes::DrawScaleBar(cv::Mat& img, const Limits& l) const {
  const double metres = ScaleBarLength(l.x1 - l.x0);
  const int len = int(std::lround(metres / (l.x1 - l.x0) * area_.width));
  // Bottom left inside, or below the legend when the legend is outside (the data fills the area).
  const int x0 = legend_outside_ ? area_.x + area_.width + 24 : area_.x + 14;
  const cv::Point a(x0, area_.y + area_.height - 14), b = a + cv::Point(len, 0);
  const std::string text = TickLabel(metres, metres) + " m";
  cv::rectangle(img, a + cv::Point(-6, -22), b + cv::Point(6, 6), cv::Scalar::all(255), cv::FILLED);
  cv::line(img, a, b, Bgr(kBlack), 3);
  for (const cv::Point& end : {a, b}) cv::line(img, end + cv::Point(0, -5), end + cv::Point(0, 3), Bgr(kBlack), 1);
  Text(img, text, {(a.x + b.x) / 2, a.y - 12}, kTickFont, kBlack, 0);
}

void Axes::Render(cv::Mat& img) const {
  const Limits l = Resolved();
  DrawFrame(img, l);
  DrawItems(img, l);
  if (equal_aspect_) DrawScaleBar(img, l);
  DrawLegend(img, l);
}

Axes& Figure::AddAxes(PixelRect area) {
  axes_.push_back(std::make_unique<Axes>(area));
  return *axes_.back();
}

void Figure::Save(const std::filesystem::path& png) const {
  cv::Mat img(height_, width_, CV_8UC3, cv::Scalar::all(255));
  for (const auto& axes : axes_) axes->Render(img);
  if (!title_.empty()) Text(img, title_, {width_ / 2, 14}, kTitleFont, kBlack, 0, width_ - 12);
  for (size_t i = 0; i < notes_.size(); ++i) {
    Text(img, notes_[i], {8, height_ - 12 - 18 * int(notes_.size() - 1 - i)}, kTickFont, {60, 60, 60}, -1, width_ - 16);
  }
  WritePngAtomically(png, img);
}

}  // namespace lslam::plot
