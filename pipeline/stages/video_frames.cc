#include "pipeline/stages/video_frames.h"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "pipeline/base/error.h"

namespace vantage {

namespace fs = std::filesystem;

std::string VideoFrameOptions::Check() const {
  if (std::string why = motion.Check(); !why.empty()) return why;
  return keyframes.Check();
}

nlohmann::json VideoFrameOptions::RuleJson() const {
  const KeyframeOptions& k = keyframes;
  return {
      {"name", "parallax-and-sharpness"},
      {"statement",
       "track corners between consecutive frames (pyramidal Lucas-Kanade, "
       "forward-backward checked); sum the median displacement per frame "
       "as a fraction of the image diagonal; keep a frame each "
       "target_parallax, choosing among the frames within window * "
       "target_parallax of the target the one nearest it whose sharpness "
       "(variance of the Laplacian over its median in sharpness_frames "
       "frames) is at least sharpness_ratio of the sharpest, widening the "
       "window to wide_window when no candidate reaches min_sharpness; keep "
       "the frames either side of a tracking collapse (fewer than "
       "min_tracked features or min_tracked_fraction of the previous "
       "frame's)"},
      {"target_parallax", k.target_parallax},
      {"window", k.window},
      {"sharpness_ratio", k.sharpness_ratio},
      {"min_sharpness", k.min_sharpness},
      {"wide_window", k.wide_window},
      {"sharpness_frames", k.sharpness_frames},
      {"min_tracked", k.min_tracked},
      {"min_tracked_fraction", k.min_tracked_fraction},
      {"noise_parallax", k.noise_parallax},
      {"min_segment_frames", k.min_segment_frames},
      {"tracking_size_px", motion.tracking_size},
      {"max_corners", motion.max_corners},
      {"min_corner_distance", motion.min_corner_distance},
      {"max_forward_backward", motion.max_forward_backward},
  };
}

nlohmann::json VideoFrames::ToJson() const {
  nlohmann::json kept_json = nlohmann::json::array();
  nlohmann::json stamps = nlohmann::json::array();
  for (const KeptVideoFrame& f : kept) {
    kept_json.push_back({{"frame", f.index},
                         {"time_s", f.time_s},
                         {"name", f.name},
                         {"reason", ToString(f.reason)},
                         {"parallax", f.parallax},
                         {"relative_sharpness", f.relative_sharpness}});
    stamps.push_back(f.time_s);
  }
  return {{"source", source},
          {"frames_dir", frames_dir},
          {"width", width},
          {"height", height},
          {"fps", fps},
          {"declared_frames", declared_frames},
          {"frames_decoded", decoded_frames},
          {"frames_kept", kept.size()},
          {"collapses", collapses},
          {"total_parallax", total_parallax},
          {"rule", rule},
          {"time_stamps_kept_s", stamps},
          {"kept", kept_json}};
}

nlohmann::json VideoFramesRecord(const VideoFrames& frames) {
  nlohmann::json j = frames.ToJson();
  j["fingerprint"] = frames.fingerprint;
  return j;
}

VideoFrames ReadVideoFramesRecord(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    VideoFrames v;
    v.source = j.at("source").get<std::string>();
    v.frames_dir = j.at("frames_dir").get<std::string>();
    v.width = j.at("width").get<int>();
    v.height = j.at("height").get<int>();
    v.fps = j.at("fps").get<double>();
    v.declared_frames = j.at("declared_frames").get<int64_t>();
    v.decoded_frames = j.at("frames_decoded").get<int64_t>();
    v.collapses = j.at("collapses").get<int>();
    v.total_parallax = j.at("total_parallax").get<double>();
    v.rule = j.at("rule");
    v.fingerprint = j.at("fingerprint");
    for (const nlohmann::json& f : j.at("kept")) {
      KeptVideoFrame k;
      k.index = f.at("frame").get<int64_t>();
      k.time_s = f.at("time_s").get<double>();
      k.name = f.at("name").get<std::string>();
      const std::string reason = f.at("reason").get<std::string>();
      for (KeepReason r : {KeepReason::kStart, KeepReason::kParallax,
                           KeepReason::kBeforeCollapse,
                           KeepReason::kAfterCollapse, KeepReason::kEnd}) {
        if (reason == ToString(r)) k.reason = r;
      }
      k.parallax = f.at("parallax").get<double>();
      k.relative_sharpness = f.at("relative_sharpness").get<double>();
      v.kept.push_back(k);
    }
    return v;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": damaged frame record (" + e.what() +
                     "); remove the workspace's frames.json and frames/");
  }
}

nlohmann::json VideoFingerprint(const std::string& video,
                                const VideoFrameOptions& options) {
  // Unreadable attributes give zeros: the video was opened already, and a
  // zero only makes a later run decode again.
  std::error_code path_error, size_error, time_error;
  const fs::path absolute = fs::absolute(video, path_error);
  const auto size = fs::file_size(video, size_error);
  const auto modified = fs::last_write_time(video, time_error);
  return {
      {"source", absolute.lexically_normal().string()},
      {"bytes", size_error ? 0 : static_cast<uint64_t>(size)},
      {"modified_ns",
       time_error ? 0
                  : static_cast<int64_t>(
                        std::chrono::duration_cast<std::chrono::nanoseconds>(
                            modified.time_since_epoch())
                            .count())},
      {"rule", options.RuleJson()}};
}

}  // namespace vantage
