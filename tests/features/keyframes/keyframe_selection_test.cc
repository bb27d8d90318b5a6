// The frame-selection rule (features/keyframes/keyframe_selection.h) on
// synthetic schedules of per-frame parallax, tracking and sharpness, where
// the frames it must keep follow from the rule by hand.
#include "features/keyframes/keyframe_selection.h"

#include <gtest/gtest.h>

#include <vector>

namespace vantage {
namespace {

// `count` frames moving `step` of the diagonal each, equally sharp and
// fully tracked.
void Append(std::vector<FrameMeasurement>* frames, int count, double step,
            double sharpness = 100) {
  for (int i = 0; i < count; ++i) {
    FrameMeasurement m;
    m.step_parallax = frames->empty() ? 0 : step;
    m.tracked = 300;
    m.tracked_fraction = 0.95;
    m.sharpness = sharpness;
    frames->push_back(m);
  }
}

std::vector<size_t> KeptFrames(const KeyframeSelection& selection) {
  std::vector<size_t> kept;
  for (const KeptFrame& k : selection.kept) kept.push_back(k.frame);
  return kept;
}

// A target of 1/16 and steps of 1/128 and 1/32 are exact in binary, so
// the parallax sums below are exact and every "nearest the target" and
// window edge is unambiguous.
constexpr double kTarget = 1.0 / 16;
constexpr double kSlow = kTarget / 8;  // a frame each 8 frames
constexpr double kFast = kTarget / 2;  // a frame each 2 frames

KeyframeSelection Select(const std::vector<FrameMeasurement>& frames) {
  KeyframeOptions options;
  options.target_parallax = kTarget;
  return SelectKeyframes(frames, options);
}

TEST(KeyframeSelection, KeepsAFrameEachTargetParallax) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 41, kSlow);  // parallax 40 / 8 = 5 targets
  const KeyframeSelection s = Select(frames);
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 16, 24, 32, 40}));
  EXPECT_EQ(s.kept.front().reason, KeepReason::kStart);
  EXPECT_EQ(s.kept[1].reason, KeepReason::kParallax);
  EXPECT_NEAR(s.kept[1].parallax, kTarget, 1e-12);
  EXPECT_EQ(s.collapses, 0);
  EXPECT_NEAR(s.total_parallax, 5 * kTarget, 1e-12);
}

TEST(KeyframeSelection, FastMotionKeepsMoreFramesThanSlowMotion) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 33, kSlow);  // frames 0..32: 4 targets
  Append(&frames, 16, kFast);  // frames 33..48: 8 targets
  const KeyframeSelection s = Select(frames);
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 16, 24, 32, 34, 36, 38,
                                                40, 42, 44, 46, 48}));
  // 32 slow frames keep 4, 16 fast frames keep 8: per frame, four times
  // as many where the view moves four times as fast.
}

TEST(KeyframeSelection, ABlurredFrameAtTheTargetIsSkippedForItsSharpNeighbour) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 33, kSlow);
  frames[16].sharpness = 30;  // motion blur: 0.3 of its neighbours
  frames[17].sharpness = 30;
  const KeyframeSelection s = Select(frames);
  // 15 is the sharp frame nearest 16 (one frame short of the target; 17 is
  // blurred too); the next target counts from 15.
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 15, 23, 31}));
  EXPECT_NEAR(s.kept[2].relative_sharpness, 1.0, 1e-12);
  // The end (frame 32, 1/8 target past 31) is too close to keep.
}

TEST(KeyframeSelection, ABlurredStretchWidensTheWindowToASharpFrame) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 33, kSlow);
  for (int i = 13; i <= 20; ++i) frames[i].sharpness = 30;
  const KeyframeSelection s = Select(frames);
  // After 8 the window (14..18) is all blurred: widened to +-0.5 targets
  // (12..20), 12 is the only sharp frame. After 12 the window (18..22)
  // holds sharp 21 and 22: 21 is nearer the target. The end, 32, is 3/8
  // of a target past 29.
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 12, 21, 29, 32}));
  for (const KeptFrame& k : s.kept) EXPECT_EQ(k.relative_sharpness, 1.0);
}

TEST(KeyframeSelection, SlightlySofterFramesStillCountAsSharp) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 17, kSlow);
  frames[8].sharpness = 85;  // within 0.8 of the sharpest candidate
  const KeyframeSelection s = Select(frames);
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 16}));
}

TEST(KeyframeSelection, AStandstillKeepsNoFrames) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 17, kSlow);    // 0..16: keeps 0, 8, 16
  Append(&frames, 60, 0.00005);  // 17..76: tracking jitter on a standstill
  Append(&frames, 16, kSlow);    // 77..92: moving again
  const KeyframeSelection s = Select(frames);
  // The jitter is below the noise floor: the parallax stays at 16 slow
  // steps until 77, then 8 more reach the target at 84 and 92.
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 16, 84, 92}));

  std::vector<FrameMeasurement> still;
  Append(&still, 200, 0.0);
  EXPECT_EQ(KeptFrames(Select(still)), (std::vector<size_t>{0}));
}

TEST(KeyframeSelection, ACutKeepsTheFramesEitherSideOfIt) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 29, kSlow);  // 0..28: keeps 0, 8, 16, 24
  Append(&frames, 17, kSlow);  // 29..45
  frames[29].tracked = 3;      // nothing follows across the cut
  frames[29].tracked_fraction = 0.01;
  const KeyframeSelection s = Select(frames);
  // 28 (4/8 of a target past 24: more than the 0.3 that makes an end worth
  // keeping), then 29 starts anew: 29, 37, 45.
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 16, 24, 28, 29, 37, 45}));
  EXPECT_EQ(s.kept[4].reason, KeepReason::kBeforeCollapse);
  EXPECT_EQ(s.kept[5].reason, KeepReason::kAfterCollapse);
  EXPECT_EQ(s.collapses, 1);
  EXPECT_EQ(s.segments, 2);
}

TEST(KeyframeSelection, FramesInsideARunOfCollapsesAreNotKept) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 17, kSlow);  // 0..16
  Append(&frames, 5, kSlow);   // 17..21: each frame lost (a fast turn)
  Append(&frames, 17, kSlow);  // 22..38
  for (int i = 17; i <= 22; ++i) frames[i].tracked_fraction = 0.1;
  const KeyframeSelection s = Select(frames);
  // 17..21 are one-frame segments; 22 starts the next one.
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 16, 22, 30, 38}));
  EXPECT_EQ(s.collapses, 6);
}

TEST(KeyframeSelection, ABlurredFirstFrameGivesWayToASharpOne) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 17, kSlow);
  frames[0].sharpness = 20;
  const KeyframeSelection s = Select(frames);
  // Candidates for the start: within 0.3 targets (frames 0..2); 1 is the
  // sharp one nearest the start. Then 9, and 16 (7/8 of a target past 9,
  // the candidate nearest the target).
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{1, 9, 16}));
}

TEST(KeyframeSelection, KeepsTheLastFramesWhenTheyMovedEnough) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 13, kSlow);  // 0..12: 1.5 targets
  const KeyframeSelection s = Select(frames);
  // Half a target after 8: more than 0.3 of one, so the end is kept.
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 8, 12}));
  EXPECT_EQ(s.kept.back().reason, KeepReason::kEnd);
  EXPECT_NEAR(s.kept.back().parallax, kTarget / 2, 1e-12);

  frames.resize(11);  // 0..10: a quarter target after 8
  EXPECT_EQ(KeptFrames(Select(frames)), (std::vector<size_t>{0, 8}));
}

TEST(KeyframeSelection, AStepOverTheWholeWindowKeepsTheFrameAfterIt) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 3, kSlow);
  Append(&frames, 1, 2 * kTarget);  // frame 3: twice the target at once
  const KeyframeSelection s = Select(frames);
  EXPECT_EQ(KeptFrames(s), (std::vector<size_t>{0, 3}));
}

TEST(KeyframeSelection, SharpnessIsRelativeToTheFramesAround) {
  std::vector<FrameMeasurement> frames;
  Append(&frames, 40, kSlow, 100);
  Append(&frames, 40, kSlow, 1000);  // another scene: more texture
  const std::vector<double> relative = RelativeSharpness(frames, 31);
  EXPECT_DOUBLE_EQ(relative[5], 1.0);
  EXPECT_DOUBLE_EQ(relative[75], 1.0);
}

TEST(KeyframeSelection, OptionsOutOfRangeAreRefused) {
  KeyframeOptions o;
  EXPECT_EQ(o.Check(), "");
  o.target_parallax = 0;
  EXPECT_NE(o.Check(), "");
  o = {};
  o.window = 0.6;
  EXPECT_NE(o.Check(), "");
  o = {};
  o.noise_parallax = o.target_parallax;
  EXPECT_NE(o.Check(), "");
}

}  // namespace
}  // namespace vantage
