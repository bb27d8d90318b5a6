#include "pipeline/stages/video_frames_stage.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/files/atomic_write.h"
#include "io/images/image_reader.h"
#include "io/video/frame_writer.h"
#include "io/video/video_reader.h"
#include "pipeline/base/error.h"
#include "pipeline/base/stopwatch.h"

namespace vantage {

namespace {

namespace fs = std::filesystem;

std::string Percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f%%", 100 * fraction);
  return text;
}

// Progress lines every 5% of the video (every second of 30 fps video when
// the container declares no length): one line per frame would flood a log
// with hundreds.
size_t ProgressStep(size_t total) {
  return total > 0 ? std::max<size_t>(1, total / 20) : 30;
}

struct Measured {
  VideoInfo info;
  std::vector<FrameMeasurement> frames;
  std::vector<double> times_s;
};

// Pass 1: every frame measured, one frame in memory at a time.
Measured MeasureVideo(const VideoFramesStageOptions& o, std::ostream& log) {
  VideoReader reader(o.video);
  Measured m;
  m.info = reader.info();
  const size_t expected = static_cast<size_t>(m.info.declared_frames);
  Progress progress("video", "frames measured", expected, log, o.progress);
  FrameMotionMeter meter(o.frames.motion);
  VideoFrame frame;
  while (reader.Read(&frame)) {
    m.frames.push_back(meter.Measure(frame.image));
    m.times_s.push_back(frame.time_s);
    const size_t done = m.frames.size();
    if (done % ProgressStep(expected) == 0 || done == expected) {
      progress.Update(std::min(done, expected));
    }
  }
  progress.Finish();
  return m;
}

// Pass 2: the kept frames written, in order. A partial folder from a
// killed run is replaced (the record, written after, says it is complete).
void WriteKeptFrames(const VideoFramesStageOptions& o,
                     const VideoFrames& frames, std::ostream& log) {
  fs::remove_all(frames.frames_dir);
  fs::create_directories(frames.frames_dir);
  VideoReader reader(o.video);
  const size_t total = frames.kept.size();
  Progress progress("video", "frames written", total, log, o.progress);
  size_t next = 0;
  VideoFrame frame;
  while (next < total && reader.Read(&frame)) {
    if (frame.index != frames.kept[next].index) continue;
    WriteFramePng(frame.image,
                  frames.frames_dir + "/" + frames.kept[next].name);
    ++next;
    if (next % ProgressStep(total) == 0 || next == total) {
      progress.Update(next);
    }
  }
  progress.Finish();
  if (next < frames.kept.size()) {
    throw InputError(o.video + ": frame " +
                     std::to_string(frames.kept[next].index) +
                     " decoded the first time but not the second (did the "
                     "file change while it was read?)");
  }
}

bool AllFramesPresent(const VideoFrames& frames, const std::string& dir) {
  std::error_code error;
  for (const KeptVideoFrame& f : frames.kept) {
    if (!fs::is_regular_file(dir + "/" + f.name, error)) return false;
  }
  return !frames.kept.empty();
}

}  // namespace

bool IsVideoInput(const std::string& path) {
  std::error_code error;
  // A missing file named as a video gets the video's message ("no such
  // video file") rather than the folder's.
  if (!fs::exists(path, error)) return HasVideoExtension(path);
  return fs::is_regular_file(path, error) && !HasImageFileSuffix(path);
}

void CheckVideoDecodes(const std::string& path) { VideoReader probe(path); }

VideoFramesStageSummary RunVideoFramesStage(const VideoFramesStageOptions& o,
                                            std::ostream& log) {
  if (std::string why = o.frames.Check(); !why.empty()) {
    throw InputError("video frame selection: " + why);
  }
  const std::string frames_dir = o.workspace + "/frames";
  const std::string record = o.workspace + "/frames.json";
  const nlohmann::json fingerprint = VideoFingerprint(o.video, o.frames);
  Progress notes("video", "frames", 0, log, o.progress);
  VideoFramesStageSummary summary;
  std::error_code error;
  if (fs::exists(record, error)) {
    VideoFrames earlier = ReadVideoFramesRecord(record);
    if (earlier.fingerprint != fingerprint) {
      throw InputError(o.workspace + ": holds the frames of " + earlier.source +
                       " chosen from another file or with other options "
                       "(frames.json); use another workspace (-w)");
    }
    if (AllFramesPresent(earlier, frames_dir)) {
      earlier.source = o.video;
      earlier.frames_dir = frames_dir;
      notes.Info("video: " + std::to_string(earlier.kept.size()) +
                 " frames of " + o.video +
                 " chosen by an earlier run, reused (" + record + ")");
      summary.frames = earlier;
      summary.reused = true;
      return summary;
    }
  }

  const Stopwatch measure_start;
  const Measured measured = MeasureVideo(o, log);
  const KeyframeSelection selection =
      SelectKeyframes(measured.frames, o.frames.keyframes);
  summary.measure_seconds = measure_start.Seconds();

  VideoFrames& v = summary.frames;
  v.source = o.video;
  v.frames_dir = frames_dir;
  v.width = measured.info.width;
  v.height = measured.info.height;
  v.fps = measured.info.fps;
  v.declared_frames = measured.info.declared_frames;
  v.decoded_frames = static_cast<int64_t>(measured.frames.size());
  v.collapses = selection.collapses;
  v.total_parallax = selection.total_parallax;
  v.rule = o.frames.RuleJson();
  v.fingerprint = fingerprint;
  for (const KeptFrame& k : selection.kept) {
    KeptVideoFrame f;
    f.index = static_cast<int64_t>(k.frame);
    f.time_s = measured.times_s[k.frame];
    f.name = FrameFileName(f.index);
    f.reason = k.reason;
    f.parallax = k.parallax;
    f.relative_sharpness = k.relative_sharpness;
    v.kept.push_back(f);
  }
  notes.Info(
      "video: " + o.video + ": " + std::to_string(v.decoded_frames) +
      " frames, " + std::to_string(v.width) + "x" + std::to_string(v.height) +
      "; kept " + std::to_string(v.kept.size()) + " (one each " +
      Percent(o.frames.keyframes.target_parallax) +
      " of the diagonal of parallax, " + Percent(v.total_parallax) +
      " in all; " + std::to_string(v.collapses) + " tracking collapses)");
  if (v.kept.size() < 2) {
    throw InputError(
        o.video + ": only " + std::to_string(v.kept.size()) + " of " +
        std::to_string(v.decoded_frames) + " frames kept: the view moved " +
        Percent(v.total_parallax) +
        " of the frame's diagonal in all, and a frame is kept each " +
        Percent(o.frames.keyframes.target_parallax) +
        "; a reconstruction needs two");
  }

  const Stopwatch write_start;
  WriteKeptFrames(o, v, log);
  WriteFileAtomically(record, VideoFramesRecord(v).dump(2) + "\n");
  summary.write_seconds = write_start.Seconds();
  return summary;
}

}  // namespace vantage
