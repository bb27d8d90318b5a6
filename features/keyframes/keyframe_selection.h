// Which frames of a video to reconstruct from: chosen by parallax and
// sharpness, not every n-th frame, as a pure function of the per-frame
// measurements (frame_measurement.h), so it is tested on synthetic
// schedules and gives the same frames for the same video.
//
// The rule; every distance is a fraction of the image diagonal, so a video
// keeps the same frames at any resolution, and the parallax is summed over
// frames, so it keeps about the same frames at any frame rate:
//  1. Tracking collapses at frame i when fewer than `min_tracked` (20)
//     features, or fewer than `min_tracked_fraction` (30%) of those of
//     frame i-1, are tracked into it: a cut, a fast turn, a blank frame.
//     Collapses split the video into segments of continuous tracking;
//     segments shorter than `min_segment_frames` (3) keep nothing (the
//     frames inside a run of collapses are blurred or blank).
//  2. In a segment, parallax P accumulates the frames' step parallax (the
//     median feature displacement from the previous frame; steps below
//     `noise_parallax`, 0.02%, ~0.15 px at 640x360, count as zero, so
//     tracking jitter on a standstill never adds up to a frame).
//  3. Sharpness is normalised by the median of the `sharpness_frames` (31)
//     frames centred on the frame: 1 is as sharp as the frames around it.
//  4. Each choice is made among a window of candidate frames: those whose
//     normalised sharpness is at least `sharpness_ratio` (0.8) of the
//     sharpest candidate's are "sharp enough", and of these the one
//     nearest the window's aim is kept (the earliest on a tie). So a frame
//     much blurrier than its neighbours is never kept when a sharper one
//     is in the window, and a video of equally sharp frames keeps the
//     frames nearest the aim.
//  5. A segment's first kept frame: candidates with P <= w T from its start
//     (T = `target_parallax`, 4%; w = `window`, 0.3), aim its first frame.
//  6. Then, from each kept frame k: candidates with P - P(k) within
//     [(1 - w) T, (1 + w) T] (the first frame past (1 - w) T if a single
//     step jumps over the window), aim P - P(k) = T.
//  7. A segment's end (a collapse or the video's end), if it moved at
//     least w T since the last kept frame: candidates within w T of the
//     end and at least w T past the last kept frame, aim the end. So a cut
//     keeps a frame on either side of it, and a standstill keeps none.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "features/keyframes/frame_measurement.h"

namespace vantage {

struct KeyframeOptions {
  double target_parallax = 0.04;      // T: between kept frames, of the diagonal
  double window = 0.3;                // w: candidates within +-w T of the aim
  double sharpness_ratio = 0.8;       // "sharp enough": of the best candidate
  double min_sharpness = 0.7;         // below, relative (rule 3): widen
  double wide_window = 0.5;           // the widened window, in targets
  int sharpness_frames = 31;          // frames of the sharpness median (odd)
  int min_tracked = 20;               // fewer tracked features: collapse
  double min_tracked_fraction = 0.3;  // of the previous frame's: collapse
  double noise_parallax = 0.0002;     // smaller steps count as zero
  int min_segment_frames = 3;         // shorter segments keep nothing

  std::string Check() const;  // empty if valid, else what is wrong
};

enum class KeepReason {
  kStart,           // the video's first kept frame
  kParallax,        // the target parallax since the last kept frame
  kBeforeCollapse,  // the last frame tracked before a collapse
  kAfterCollapse,   // the first kept frame after a collapse
  kEnd,             // the video's last moving frames
};
const char* ToString(KeepReason reason);

struct KeptFrame {
  size_t frame = 0;  // index into the measurements
  KeepReason reason = KeepReason::kStart;
  // Parallax since the previous kept frame of its segment (0 for a
  // segment's first), of the diagonal.
  double parallax = 0;
  double relative_sharpness = 1;  // normalised as in rule 3
};

struct KeyframeSelection {
  std::vector<KeptFrame> kept;  // in frame order
  int collapses = 0;            // frames where tracking collapsed
  int segments = 0;             // of continuous tracking, short ones too
  double total_parallax = 0;    // summed over the segments, of the diagonal
};

// `frames` in decoding order. Throws nothing; options must pass Check().
KeyframeSelection SelectKeyframes(const std::vector<FrameMeasurement>& frames,
                                  const KeyframeOptions& options = {});

// Normalised sharpness of every frame (rule 3).
std::vector<double> RelativeSharpness(
    const std::vector<FrameMeasurement>& frames, int window_frames);

}  // namespace vantage
