// Synthetic videos with known motion for the frame-selection tests: a room
// corner (a back wall, a floor and three cards at other depths, each with
// its own procedural texture) seen by a camera that moves sideways while
// turning towards the middle, so near and far surfaces move apart
// (parallax). Frames are drawn plane by plane, far to near, through each
// plane's homography; the true image motion between two frames comes from
// casting rays into the same planes.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vantage::testing {

// Discs and rectangles of random colours and sizes on grey, lightly
// blurred: corners and blobs at every scale, for trackers and SIFT alike.
cv::Mat MakeTexture(int width, int height, uint32_t seed);

// The camera at path position s (-1 .. 1): centre (3 s, 0, -7), turned
// 6 s degrees towards the middle; focal length the image diagonal, so a
// frame shows the same field of view, whatever its size, across the
// diagonal.
// A textured card that moves on its own (a passer-by, a car): where it is
// in one frame, drawn in front of the room.
struct MovingCard {
  Eigen::Vector3d origin, u, v;  // corners origin + [0,1] u + [0,1] v
  cv::Mat texture;
};

class SyntheticRoom {
 public:
  SyntheticRoom();
  // The view from `s` at `width` x `height`, 8-bit BGR; with `card`, the
  // card drawn over the room, and `card_pixels` (if given) set to 255
  // where any of it shows, 0 elsewhere.
  cv::Mat Render(double s, int width, int height,
                 const MovingCard* card = nullptr,
                 cv::Mat* card_pixels = nullptr) const;
  // The true camera at `s`: world-to-camera rotation and centre.
  static void CameraAt(double s, Eigen::Matrix3d* R, Eigen::Vector3d* center);
  // The median image displacement of the scene from `s0` to `s1`, as a
  // fraction of the diagonal, over a grid of 40 x 30 rays (a frame's
  // measure of parallax, known exactly).
  double MedianDisplacement(double s0, double s1, int width, int height) const;

 private:
  struct Quad {
    Eigen::Vector3d origin, u, v;  // corners origin + [0,1] u + [0,1] v
    cv::Mat texture;
  };
  std::vector<Quad> quads_;
};

// Path positions of `frames` frames from `from` to `to`, evenly spaced.
std::vector<double> LinearPath(int frames, double from = -1, double to = 1);

// Writes the frames of `path` as a video through OpenCV's FFmpeg backend
// (fourcc e.g. MJPG for .avi, mp4v for .mp4). Returns an empty string, or
// why the backend could not write it (for a test to skip with).
std::string WriteSyntheticVideo(const std::string& file, int fourcc,
                                const std::vector<double>& path, int width,
                                int height, double fps = 30);

// The sum over consecutive frames of MedianDisplacement: the parallax the
// frame selection should measure over the whole path.
double TrueParallax(const SyntheticRoom& room, const std::vector<double>& path,
                    int width, int height);

}  // namespace vantage::testing
