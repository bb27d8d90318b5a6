#include "pipeline/base/progress.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

namespace vantage {
namespace {

TEST(Progress, LinesModePrintsOneLinePerUpdateWithEta) {
  std::ostringstream out;
  Progress progress("features", "images", 4, out, ProgressMode::kAuto);
  EXPECT_EQ(progress.mode(), ProgressMode::kLines);  // not a terminal
  progress.Advance();
  progress.Advance();
  progress.Note("features: bad image x.jpg: corrupt");
  progress.Update(4);
  progress.Finish();
  const std::string text = out.str();
  EXPECT_NE(text.find("features: 1 / 4 images, "), std::string::npos) << text;
  EXPECT_NE(text.find("ETA"), std::string::npos) << text;
  EXPECT_NE(text.find("features: 4 / 4 images"), std::string::npos) << text;
  EXPECT_NE(text.find("bad image x.jpg"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  // The last line has no ETA: nothing is left.
  EXPECT_EQ(text.substr(text.rfind("4 / 4")).find("ETA"), std::string::npos);
}

// A log of a long stage: the first line, one per hundredth of the total
// after it, and the last.
TEST(Progress, LinesModePrintsAtMostAHundredLines) {
  std::ostringstream out;
  Progress progress("match", "pairs", 1048, out, ProgressMode::kLines);
  for (int i = 0; i < 1048; ++i) progress.Advance();
  progress.Finish();
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 101) << text;
  EXPECT_NE(text.find("match: 1048 / 1048 pairs"), std::string::npos);
  EXPECT_NE(text.find("match: 1 / 1048"), std::string::npos);
  EXPECT_EQ(text.find("match: 2 / 1048"), std::string::npos);
  EXPECT_NE(text.find("match: 11 / 1048"), std::string::npos);  // 1%
}

// A stage that reports its total again and again (the global mapper
// places every image at once, then reports each) prints its last line once.
TEST(Progress, LinesModePrintsTheTotalOnce) {
  std::ostringstream out;
  Progress progress("mapper", "images registered", 292, out,
                    ProgressMode::kLines);
  for (int i = 0; i < 292; ++i) progress.Update(292);
  progress.Finish();
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE(text.find("mapper: 292 / 292 images registered"), std::string::npos)
      << text;
}

TEST(Progress, BarModeRedrawsInPlaceAndEndsTheLine) {
  std::ostringstream out;
  {
    Progress progress("match", "pairs", 2, out, ProgressMode::kBar);
    progress.Advance();
    progress.Advance();
  }  // the destructor ends the line
  const std::string text = out.str();
  EXPECT_NE(text.find("\r\033[Kmatch ["), std::string::npos) << text;
  EXPECT_NE(text.find("] 2 / 2 pairs"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
}

TEST(Progress, QuietModeKeepsOnlyNotes) {
  std::ostringstream out;
  Progress progress("features", "images", 3, out, ProgressMode::kQuiet);
  progress.Advance(3);
  progress.Info("features: 3 images");
  progress.Note("features: bad image y.png: not an image");
  progress.Finish();
  EXPECT_EQ(out.str(), "features: bad image y.png: not an image\n");
}

TEST(Progress, DurationsReadNaturally) {
  EXPECT_EQ(FormatDuration(0.42), "0.4 s");
  EXPECT_EQ(FormatDuration(12.4), "12 s");
  EXPECT_EQ(FormatDuration(245), "4 min 05 s");
  EXPECT_EQ(FormatDuration(3720), "1 h 02 min");
}

}  // namespace
}  // namespace vantage
