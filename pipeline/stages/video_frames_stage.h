// `vantage reconstruct VIDEO`'s first stage: the video decoded twice, once
// to measure every frame's motion and sharpness (features/keyframes) and
// choose the frames to keep, once to write the chosen frames into the
// workspace (video_frames.h), so memory holds one frame at a time whatever
// the video's length. A workspace that already holds the frames of the
// same video under the same rule is reused without decoding; one holding
// another video's frames is refused.
#pragma once

#include <ostream>
#include <string>

#include "pipeline/base/progress.h"
#include "pipeline/stages/video_frames.h"

namespace vantage {

struct VideoFramesStageOptions {
  std::string video;      // the file
  std::string workspace;  // frames go to WORKSPACE/frames
  VideoFrameOptions frames;
  ProgressMode progress = ProgressMode::kAuto;
};

struct VideoFramesStageSummary {
  VideoFrames frames;
  bool reused = false;  // from an earlier run's frames.json
  double measure_seconds = 0;
  double write_seconds = 0;
};

// Whether `path` is to be read as a video: a file (not a folder) that is
// not named as a photo, or a missing file named as a video (.mp4, ...);
// the decoder then says whether it is one.
bool IsVideoInput(const std::string& path);

// Opens `path` and decodes its first frame, so that a file that is no video
// is refused before anything is written. Throws InputError naming it.
void CheckVideoDecodes(const std::string& path);

// Throws InputError naming the video for one that cannot be decoded, or
// that gives fewer than two frames to keep (a standstill), and for a
// workspace holding another video's frames; IoError if frames cannot be
// written.
VideoFramesStageSummary RunVideoFramesStage(
    const VideoFramesStageOptions& options, std::ostream& log);

}  // namespace vantage
