// `vantage reconstruct` on the shared phone video (../shared/datasets/video/
// beer-can.mp4: 706 frames, 720x1280, walking round a can): the frames
// chosen by parallax and sharpness make one model holding all of them, in
// less time than every third frame (the usual way to feed a video to a
// photo pipeline) reconstructed as a folder. Minutes on 2 cores; skipped
// when ../shared/datasets is absent.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// CPU seconds (user and system) of this process's ended children, or of
// itself: the work a run did, which other tests running beside it on the
// same cores do not change (they do change its wall time: measured 0.33-
// 0.48 alone, 1.15 beside the Slurm tests).
double CpuSeconds(int who) {
  rusage usage{};
  getrusage(who, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

nlohmann::json ReadReport(const fs::path& out) {
  std::ifstream in(out / "report.json");
  return nlohmann::json::parse(in);
}

// Every third frame of `video` as lossless PNGs in `dir` (named as vantage
// names its frames); the number written.
int ExtractEveryThirdFrame(const std::string& video, const fs::path& dir) {
  fs::create_directories(dir);
  cv::VideoCapture capture(video, cv::CAP_FFMPEG);
  cv::Mat frame;
  int index = 0, written = 0;
  while (capture.read(frame)) {
    if (index % 3 == 0) {
      char name[32];
      std::snprintf(name, sizeof name, "frame-%06d.png", index);
      cv::imwrite((dir / name).string(), frame,
                  {cv::IMWRITE_PNG_COMPRESSION, 1});
      ++written;
    }
    ++index;
  }
  return written;
}

void Print(const std::string& what, const nlohmann::json& r) {
  const nlohmann::json& s = r["stages"];
  std::cout << what << ": " << r["images_registered"] << " / "
            << r["images_total"] << " registered, " << r["models"].size()
            << " model(s), " << r["points"] << " points, mean error "
            << r["mean_reprojection_error_px"] << " px; seconds: video "
            << (s.contains("video") ? s["video"]["seconds"].get<double>() : 0)
            << ", features " << s["features"]["seconds"] << ", matching "
            << s["matching"]["seconds"] << ", mapping "
            << s["mapping"]["seconds"] << ", total " << r["total_seconds"]
            << "\n";
}

TEST(FullSize, BeerCanVideoGivesOneModelFasterThanEveryThirdFrame) {
  const std::string video =
      std::string(VANTAGE_SHARED_DATASETS) + "/video/beer-can.mp4";
  if (!fs::exists(video)) {
    GTEST_SKIP() << video << " not found (the shared datasets are absent)";
  }
  const fs::path dir = testing::MakeTempDir("beer_can");
  const double ours_start = CpuSeconds(RUSAGE_CHILDREN);
  const testing::CommandRun run =
      testing::RunVantage("reconstruct " + video + " -o " +
                          (dir / "video").string() + " --threads 2 --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const double ours_cpu = CpuSeconds(RUSAGE_CHILDREN) - ours_start;
  const nlohmann::json ours = ReadReport(dir / "video");
  const nlohmann::json& v = ours["video"];
  EXPECT_EQ(v["frames_decoded"], 706);
  const int kept = v["frames_kept"];
  std::cout << "beer-can.mp4: " << kept << " of 706 frames kept ("
            << v["collapses"] << " tracking collapses)\n";
  Print("chosen frames", ours);
  // Measured: 100 frames at 4% of the diagonal, all in one model.
  EXPECT_GE(kept, 50);
  EXPECT_LE(kept, 200);
  EXPECT_EQ(ours["models"].size(), 1u);
  EXPECT_GE(ours["images_registered"].get<int>(), kept * 95 / 100);
  EXPECT_LT(ours["mean_reprojection_error_px"].get<double>(), 1.0);

  // The reference: every third frame, one camera, sequential neighbours.
  const auto start = std::chrono::steady_clock::now();
  const double extract_start = CpuSeconds(RUSAGE_SELF);
  const int thirds = ExtractEveryThirdFrame(video, dir / "every-third");
  const double extract_cpu = CpuSeconds(RUSAGE_SELF) - extract_start;
  const double extract_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  const double third_start = CpuSeconds(RUSAGE_CHILDREN);
  EXPECT_EQ(thirds, 236);
  const testing::CommandRun reference = testing::RunVantage(
      "reconstruct " + (dir / "every-third").string() + " -o " +
      (dir / "every-third-out").string() +
      " --single-camera --matcher sequential --threads 2 --quiet");
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const double third_cpu = CpuSeconds(RUSAGE_CHILDREN) - third_start;
  const nlohmann::json third = ReadReport(dir / "every-third-out");
  std::cout << "every third frame: " << thirds << " frames extracted in "
            << extract_seconds << " s\n";
  Print("every third frame", third);
  const double wall_ratio =
      ours["total_seconds"].get<double>() /
      (third["total_seconds"].get<double>() + extract_seconds);
  const double ratio = ours_cpu / (third_cpu + extract_cpu);
  std::cout << "CPU time, chosen frames / every third frame: " << ratio << " ("
            << ours_cpu << " / " << third_cpu + extract_cpu << " s; wall time "
            << wall_ratio << ")\n";
  // Fewer frames, so less work on any machine.
  EXPECT_LT(ratio, 0.8);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
