#include "tools/render/histogram_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "pipeline/base/error.h"
#include "tools/render/png_file.h"

namespace vantage {
namespace {

const cv::Scalar kPaper(255, 255, 255);
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kBar(180, 119, 31);  // BGR of matplotlib's first blue
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Tick step of 1, 2 or 5 times a power of ten giving about `count` ticks.
double NiceStep(double span, int count) {
  if (!(span > 0)) return 1;
  const double raw = span / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10 * power;
}

std::string Number(double v) {
  if (std::abs(v) < 1e-12) v = 0;
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

void Check(const Histogram& h) {
  if (h.counts.empty() || h.edges.size() != h.counts.size() + 1) {
    throw std::invalid_argument(
        "histogram: need one more edge than counts, got " +
        std::to_string(h.edges.size()) + " edges and " +
        std::to_string(h.counts.size()) + " counts");
  }
  for (size_t i = 0; i + 1 < h.edges.size(); ++i) {
    if (!std::isfinite(h.edges[i]) || !std::isfinite(h.edges[i + 1]) ||
        !(h.edges[i + 1] > h.edges[i])) {
      throw std::invalid_argument("histogram: edges must increase");
    }
  }
  for (double c : h.counts) {
    if (!std::isfinite(c) || c < 0) {
      throw std::invalid_argument("histogram: counts must be >= 0");
    }
  }
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale,
          int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, kInk, thickness, cv::LINE_AA);
}

cv::Size TextSize(const std::string& s, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &baseline);
}

// OpenCV draws horizontal text only: the y label is drawn into a strip and
// turned a quarter.
void VerticalText(cv::Mat& img, const std::string& s, cv::Point centre,
                  double scale) {
  const cv::Size size = TextSize(s, scale);
  cv::Mat strip(size.height * 2, size.width + 4, CV_8UC3, kPaper);
  Text(strip, s, {2, size.height + size.height / 2}, scale);
  cv::rotate(strip, strip, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect where(centre.x - strip.cols / 2, centre.y - strip.rows / 2,
                 strip.cols, strip.rows);
  where &= cv::Rect(0, 0, img.cols, img.rows);
  strip(cv::Rect(0, 0, where.width, where.height)).copyTo(img(where));
}

cv::Mat Draw(const Histogram& h, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, kPaper);
  const double scale = std::max(0.35, std::min(width, height) / 1000.0);
  const int text_h = TextSize("0", scale).height;
  const int left = 4 * text_h + TextSize("00000", scale).width;
  const int right = 3 * text_h, top = 5 * text_h, bottom = 6 * text_h;
  const cv::Rect plot(left, top, width - left - right, height - top - bottom);
  if (plot.width < 20 || plot.height < 20) {
    throw std::invalid_argument("histogram: picture too small");
  }

  const double x0 = h.edges.front(), x1 = h.edges.back();
  const double max_count = *std::max_element(h.counts.begin(), h.counts.end());
  const double y_step = NiceStep(std::max(max_count, 1.0), 5);
  const double y_max = std::max(y_step, std::ceil(max_count / y_step) * y_step);
  auto px = [&](double x) {
    return plot.x +
           static_cast<int>(std::lround((x - x0) / (x1 - x0) * plot.width));
  };
  auto py = [&](double y) {
    return plot.y + plot.height -
           static_cast<int>(std::lround(y / y_max * plot.height));
  };

  // Grid and y ticks.
  for (double y = 0; y <= y_max * (1 + 1e-9); y += y_step) {
    cv::line(img, {plot.x, py(y)}, {plot.x + plot.width, py(y)}, kGrid, 1);
    const std::string s = Number(y);
    Text(img, s,
         {plot.x - text_h - TextSize(s, scale).width, py(y) + text_h / 2},
         scale);
  }
  // Bars, one pixel apart when there is room.
  for (size_t i = 0; i < h.counts.size(); ++i) {
    if (h.counts[i] <= 0) continue;
    const int a = px(h.edges[i]), b = px(h.edges[i + 1]);
    const int gap = b - a > 3 ? 1 : 0;
    cv::rectangle(
        img, cv::Point(a + gap, py(h.counts[i])),
        cv::Point(std::max(a + gap, b - 1 - gap), plot.y + plot.height), kBar,
        cv::FILLED);
  }
  // Axes and x ticks.
  cv::line(img, {plot.x, plot.y + plot.height},
           {plot.x + plot.width, plot.y + plot.height}, kInk, 1);
  cv::line(img, {plot.x, plot.y}, {plot.x, plot.y + plot.height}, kInk, 1);
  const double x_step = NiceStep(x1 - x0, 6);
  for (double x = std::ceil(x0 / x_step - 1e-9) * x_step;
       x <= x1 + 1e-9 * x_step; x += x_step) {
    const int at = px(x);
    cv::line(img, {at, plot.y + plot.height},
             {at, plot.y + plot.height + text_h / 2}, kInk, 1);
    const std::string s = Number(x);
    Text(img, s,
         {at - TextSize(s, scale).width / 2, plot.y + plot.height + 2 * text_h},
         scale);
  }
  // Title and axis labels.
  const double title_scale = 1.4 * scale;
  const int title_thickness = 2;
  Text(img, h.title,
       {(width - TextSize(h.title, title_scale, title_thickness).width) / 2,
        3 * text_h},
       title_scale, title_thickness);
  Text(img, h.x_label,
       {plot.x + (plot.width - TextSize(h.x_label, scale).width) / 2,
        height - 2 * text_h},
       scale);
  VerticalText(img, h.y_label, {text_h * 3 / 2, plot.y + plot.height / 2},
               scale);
  return img;
}

}  // namespace

void WriteHistogramPng(const Histogram& histogram, const std::string& path,
                       int width, int height) {
  Check(histogram);
  if (width < 200 || height < 150 || width > 8192 || height > 8192) {
    throw std::invalid_argument("histogram: size out of range");
  }
  WritePngAtomically(Draw(histogram, width, height), path);
}

}  // namespace vantage
