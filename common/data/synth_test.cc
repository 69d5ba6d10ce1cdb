#include "common/data/synth.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "common/data/dataset.h"

namespace camrl::data {
namespace {
namespace fs = std::filesystem;

double MeanAbsDiff(const SynthImage& a, const SynthImage& b) {
  double sum = 0;
  for (size_t i = 0; i < a.bgr.size(); ++i) sum += std::abs(int(a.bgr[i]) - int(b.bgr[i]));
  return sum / a.bgr.size();
}

TEST(Synth, RenderingIsDeterministicForTheSeed) {
  SynthImage a = RenderSyntheticPose(5, 3, 1, 15, -30), b = RenderSyntheticPose(5, 3, 1, 15, -30);
  EXPECT_EQ(a.bgr, b.bgr);
  EXPECT_EQ(a.box.cx, b.box.cx);
  EXPECT_GT(MeanAbsDiff(a, RenderSyntheticPose(6, 3, 1, 15, -30)), 5.0);
}

TEST(Synth, PersonsAreDistinctAndSeriesAreClose) {
  SynthImage p1 = RenderSyntheticPose(1, 1, 1, 0, 0), p2 = RenderSyntheticPose(1, 2, 1, 0, 0);
  SynthImage p1s2 = RenderSyntheticPose(1, 1, 2, 0, 0);
  EXPECT_GT(MeanAbsDiff(p1, p2), 15.0);
  EXPECT_LT(MeanAbsDiff(p1, p1s2), MeanAbsDiff(p1, p2));
}

TEST(Synth, FaceBoxFollowsThePoseAsInTheRealData) {
  for (int person = 1; person <= 4; ++person) {
    SynthImage front = RenderSyntheticPose(1, person, 1, 0, 0);
    SynthImage left = RenderSyntheticPose(1, person, 1, 0, -90);   // face turned to image-right
    SynthImage right = RenderSyntheticPose(1, person, 1, 0, 90);
    SynthImage down = RenderSyntheticPose(1, person, 1, -60, 0);
    SynthImage up = RenderSyntheticPose(1, person, 1, 60, 0);
    EXPECT_GT(left.box.cx, front.box.cx + 10) << person;
    EXPECT_LT(right.box.cx, front.box.cx - 10) << person;
    EXPECT_GT(down.box.cy, up.box.cy + 10) << person;
    EXPECT_GT(front.box.w, 60) << person;
    EXPECT_LT(front.box.w, 200) << person;
    EXPECT_GT(front.box.w, left.box.w) << person;  // a profile shows a narrower face
  }
}

TEST(Synth, WritesTheHpidLayoutThatTheLoaderReadsBack) {
  fs::path dir = fs::temp_directory_path() / ("camrl_synth_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SynthOptions opt;
  opt.persons = 2;
  ASSERT_TRUE(WriteSyntheticHpid(dir.string(), opt).ok());
  EXPECT_TRUE(fs::exists(dir / "Person02/person02292+90+0.jpg"));
  EXPECT_TRUE(fs::exists(dir / "Person01/person01101-60-90.txt"));
  auto ds = LoadHpid(dir.string(), DefaultTrainPersons());
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  EXPECT_EQ(ds->persons, (std::vector<int>{1, 2}));
  EXPECT_EQ(ds->num_images(), 4 * 93);
  const PoseImage* p = ds->subjects[3].Find(0, 0);
  int lo = 255, hi = 0;
  for (std::uint8_t v : p->face) { lo = std::min<int>(lo, v); hi = std::max<int>(hi, v); }
  EXPECT_GT(hi - lo, 60) << "the face crop should show features, not a flat patch";
  EXPECT_FALSE(LoadHpid(dir.string(), DefaultTestPersons()).ok());
  fs::remove_all(dir);
}

TEST(Synth, RejectsBadOptions) {
  SynthOptions opt;
  opt.persons = 16;
  EXPECT_FALSE(WriteSyntheticHpid("/tmp/unused", opt).ok());
  opt.persons = 0;
  EXPECT_FALSE(WriteSyntheticHpid("/tmp/unused", opt).ok());
}

}  // namespace
}  // namespace camrl::data
