// A video's frames chosen for reconstruction (features/keyframes) and what
// is kept of them in the workspace: WORKSPACE/frames/frame-NNNNNN.png
// (lossless, NNNNNN the frame's decoding index) and WORKSPACE/frames.json,
// the record of the choice (the source, the rule and its parameters, each
// kept frame's index, time stamp and why it was kept). frames.json is
// written last, atomically, so a workspace holds a complete set of frames
// exactly when it holds the record.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "features/keyframes/frame_motion.h"
#include "features/keyframes/keyframe_selection.h"

namespace vantage {

struct VideoFrameOptions {
  FrameMotionOptions motion;
  KeyframeOptions keyframes;

  std::string Check() const;  // empty if valid, else what is wrong
  // The rule's name, statement and parameters, for frames.json and
  // report.json.
  nlohmann::json RuleJson() const;
};

struct KeptVideoFrame {
  int64_t index = 0;  // decoding index in the video
  double time_s = 0;  // time stamp
  std::string name;   // file name under frames/
  KeepReason reason = KeepReason::kStart;
  double parallax = 0;  // since the previous kept frame, of the diagonal
  double relative_sharpness = 1;
};

struct VideoFrames {
  std::string source;      // the video as given
  std::string frames_dir;  // WORKSPACE/frames
  int width = 0;
  int height = 0;
  double fps = 0;
  int64_t declared_frames = 0;  // by the container
  int64_t decoded_frames = 0;
  int collapses = 0;          // frames where tracking collapsed
  double total_parallax = 0;  // of the diagonal, over the whole video
  std::vector<KeptVideoFrame> kept;
  nlohmann::json rule;  // VideoFrameOptions::RuleJson()
  // What identifies the input: the source's absolute path, size and
  // modification time, and the rule; a workspace's frames are reused only
  // for the same.
  nlohmann::json fingerprint;

  nlohmann::json ToJson() const;  // frames.json without the fingerprint
};

// The record in frames.json (ToJson() plus the fingerprint).
nlohmann::json VideoFramesRecord(const VideoFrames& frames);
// Reads it back; throws InputError "PATH: ..." for a damaged record.
VideoFrames ReadVideoFramesRecord(const std::string& path);

// The fingerprint of `video` under `options` (see VideoFrames::fingerprint).
nlohmann::json VideoFingerprint(const std::string& video,
                                const VideoFrameOptions& options);

}  // namespace vantage
