#include "tests/support/synthetic_video.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>

namespace vantage::testing {
namespace {

struct View {
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;  // world to camera
  Eigen::Vector3d center;
};

View ViewAt(double s, int width, int height) {
  View view;
  const double f = std::hypot(width, height);
  view.K << f, 0, width / 2.0, 0, f, height / 2.0, 0, 0, 1;
  const double yaw = -6.0 * s * M_PI / 180;
  Eigen::Matrix3d world_from_camera;
  world_from_camera << std::cos(yaw), 0, std::sin(yaw), 0, 1, 0, -std::sin(yaw),
      0, std::cos(yaw);
  view.R = world_from_camera.transpose();
  view.center = Eigen::Vector3d(3 * s, 0, -7);
  return view;
}

// The homography from texture pixels (a, b) of a quad, the point origin +
// a/tw u + b/th v, to the view's pixels.
cv::Mat QuadHomography(const View& view, const Eigen::Vector3d& origin,
                       const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                       const cv::Mat& texture) {
  Eigen::Matrix3d M;
  M.col(0) = view.R * u / texture.cols;
  M.col(1) = view.R * v / texture.rows;
  M.col(2) = view.R * (origin - view.center);
  const Eigen::Matrix3d H = view.K * M;
  cv::Mat h_cv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h_cv.at<double>(r, c) = H(r, c);
  }
  return h_cv;
}

}  // namespace

void SyntheticRoom::CameraAt(double s, Eigen::Matrix3d* R,
                             Eigen::Vector3d* center) {
  const View view = ViewAt(s, 1, 1);
  *R = view.R;
  *center = view.center;
}

cv::Mat MakeTexture(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat texture(height, width, CV_8UC3, cv::Scalar(128, 128, 128));
  std::uniform_real_distribution<double> x(0, width), y(0, height);
  std::uniform_real_distribution<double> log_size(std::log(2.0),
                                                  std::log(40.0));
  std::uniform_int_distribution<int> colour(0, 255), shape(0, 2);
  const int count = width * height / 300;
  for (int i = 0; i < count; ++i) {
    const cv::Scalar c(colour(rng), colour(rng), colour(rng));
    const cv::Point p(static_cast<int>(x(rng)), static_cast<int>(y(rng)));
    const int r = static_cast<int>(std::exp(log_size(rng)));
    if (shape(rng) == 0) {
      cv::rectangle(texture, p, p + cv::Point(r, r * 2 / 3), c, cv::FILLED);
    } else {
      cv::circle(texture, p, r, c, cv::FILLED, cv::LINE_AA);
    }
  }
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 0.8);
  return texture;
}

SyntheticRoom::SyntheticRoom() {
  using V = Eigen::Vector3d;
  // y points down: the floor is below the camera, at y = 2.5.
  quads_.push_back({V(-10, -5, 5), V(20, 0, 0), V(0, 7.5, 0),
                    MakeTexture(1600, 600, 11)});  // back wall
  quads_.push_back({V(-10, 2.5, -3), V(20, 0, 0), V(0, 0, 8),
                    MakeTexture(1600, 640, 12)});  // floor
  quads_.push_back(
      {V(-3.5, -2, 1), V(2.5, 0, 0), V(0, 2.5, 0), MakeTexture(300, 300, 13)});
  quads_.push_back(
      {V(1, -1, 2.5), V(2.5, 0, 0.5), V(0, 2.5, 0), MakeTexture(300, 300, 14)});
  quads_.push_back(
      {V(-1, -3.5, 3.5), V(2, 0, 0), V(0, 2, 0), MakeTexture(240, 240, 15)});
}

cv::Mat SyntheticRoom::Render(double s, int width, int height,
                              const MovingCard* card,
                              cv::Mat* card_pixels) const {
  // Drawn larger and averaged down (up to 1280 px wide), so that textures
  // shrunk into a small frame do not alias.
  const int supersample = std::max(1, 1280 / width);
  const int w = width * supersample, h = height * supersample;
  const View view = ViewAt(s, w, h);
  std::vector<std::pair<double, const Quad*>> order;
  for (const Quad& q : quads_) {
    const Eigen::Vector3d middle = q.origin + 0.5 * q.u + 0.5 * q.v;
    order.push_back({(middle - view.center).norm(), &q});
  }
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  cv::Mat frame(h, w, CV_8UC3, cv::Scalar(90, 90, 90));
  for (const auto& [distance, q] : order) {
    cv::warpPerspective(q->texture, frame,
                        QuadHomography(view, q->origin, q->u, q->v, q->texture),
                        frame.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  }
  cv::Mat covered(h, w, CV_8U, cv::Scalar(0));
  if (card != nullptr) {
    const cv::Mat H =
        QuadHomography(view, card->origin, card->u, card->v, card->texture);
    cv::warpPerspective(card->texture, frame, H, frame.size(), cv::INTER_LINEAR,
                        cv::BORDER_TRANSPARENT);
    const cv::Mat full(card->texture.size(), CV_8U, cv::Scalar(255));
    cv::warpPerspective(full, covered, H, covered.size(), cv::INTER_NEAREST,
                        cv::BORDER_TRANSPARENT);
  }
  if (supersample == 1) {
    if (card_pixels != nullptr) *card_pixels = covered;
    return frame;
  }
  cv::Mat small, small_covered;
  cv::resize(frame, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  if (card_pixels != nullptr) {
    // A frame pixel shows the card if any of its samples does.
    cv::resize(covered, small_covered, cv::Size(width, height), 0, 0,
               cv::INTER_AREA);
    cv::compare(small_covered, 0, *card_pixels, cv::CMP_GT);
  }
  return small;
}

double SyntheticRoom::MedianDisplacement(double s0, double s1, int width,
                                         int height) const {
  const View a = ViewAt(s0, width, height), b = ViewAt(s1, width, height);
  const Eigen::Matrix3d K_inverse = a.K.inverse();
  std::vector<double> moved;
  for (int gy = 0; gy < 30; ++gy) {
    for (int gx = 0; gx < 40; ++gx) {
      const Eigen::Vector3d pixel((gx + 0.5) * width / 40,
                                  (gy + 0.5) * height / 30, 1);
      const Eigen::Vector3d ray = a.R.transpose() * K_inverse * pixel;
      double nearest = std::numeric_limits<double>::infinity();
      for (const Quad& q : quads_) {
        // origin + alpha u + beta v = center + t ray
        Eigen::Matrix3d A;
        A << q.u, q.v, -ray;
        const Eigen::Vector3d x =
            A.colPivHouseholderQr().solve(a.center - q.origin);
        if (x(0) >= 0 && x(0) <= 1 && x(1) >= 0 && x(1) <= 1 && x(2) > 0) {
          nearest = std::min(nearest, x(2));
        }
      }
      if (!std::isfinite(nearest)) continue;
      const Eigen::Vector3d point = a.center + nearest * ray;
      const Eigen::Vector3d seen = b.K * b.R * (point - b.center);
      moved.push_back((seen.head<2>() / seen(2) - pixel.head<2>()).norm());
    }
  }
  if (moved.empty()) return 0;
  std::nth_element(moved.begin(), moved.begin() + moved.size() / 2,
                   moved.end());
  return moved[moved.size() / 2] / std::hypot(width, height);
}

std::vector<double> LinearPath(int frames, double from, double to) {
  std::vector<double> path(frames);
  for (int i = 0; i < frames; ++i) {
    path[i] = frames > 1 ? from + (to - from) * i / (frames - 1) : from;
  }
  return path;
}

std::string WriteSyntheticVideo(const std::string& file, int fourcc,
                                const std::vector<double>& path, int width,
                                int height, double fps) {
  cv::VideoWriter writer;
  if (!writer.open(file, cv::CAP_FFMPEG, fourcc, fps,
                   cv::Size(width, height))) {
    return "OpenCV's FFmpeg backend cannot write " + file;
  }
  const SyntheticRoom room;
  for (double s : path) writer.write(room.Render(s, width, height));
  writer.release();
  return "";
}

double TrueParallax(const SyntheticRoom& room, const std::vector<double>& path,
                    int width, int height) {
  double total = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    total += room.MedianDisplacement(path[i - 1], path[i], width, height);
  }
  return total;
}

}  // namespace vantage::testing
