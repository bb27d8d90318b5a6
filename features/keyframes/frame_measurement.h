// What frame selection knows of each decoded frame of a video: how far the
// scene moved in the image since the previous frame, how much of it could
// be followed, and how sharp the frame is. Plain numbers in units that do
// not depend on the video's resolution, so that the selection
// (keyframe_selection.h) is a pure function of them.
#pragma once

namespace vantage {

struct FrameMeasurement {
  // Median displacement of the features tracked from the previous frame
  // into this one, as a fraction of the image diagonal (0 for the first
  // frame).
  double step_parallax = 0;
  // Features of the previous frame tracked into this one (forward and back
  // to within a tolerance), and their share of those detected there. The
  // first frame reports all of its features as tracked.
  int tracked = 0;
  double tracked_fraction = 1;
  // Variance of the Laplacian of the grey frame at the tracking size:
  // high for a sharp frame, low for motion blur or defocus. Only
  // comparable between frames of one video (it also grows with texture).
  double sharpness = 0;
};

}  // namespace vantage
