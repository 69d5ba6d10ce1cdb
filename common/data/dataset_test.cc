#include "common/data/dataset.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace camrl::data {
namespace {
namespace fs = std::filesystem;

std::string RealHpidDir() {
  const char* src = std::getenv("CAMRL_SOURCE_DIR");
  std::string dir = std::string(src ? src : ".") + "/../shared/hpid";
  return fs::is_directory(dir + "/Person01") ? dir : "";
}

// A complete, valid person folder of flat grey images (the loader's minimal valid input).
void WriteFlatPerson(const fs::path& root, int person) {
  fs::create_directories(root / HpidPersonDir(person));
  cv::Mat img(kHpidHeight, kHpidWidth, CV_8UC3, cv::Scalar(90, 120, 150));
  std::vector<uchar> jpg;
  cv::imencode(".jpg", img, jpg);
  for (int s = 1; s <= 2; ++s) {
    for (int i = 0; i < kPosesPerSeries; ++i) {
      HpidName n{person, s, i, 0, 0};
      HpidPoseOfIndex(i, &n.tilt, &n.pan);
      fs::path stem = root / HpidPersonDir(person) / HpidFileStem(n);
      std::ofstream(stem.string() + ".jpg", std::ios::binary)
          .write(reinterpret_cast<const char*>(jpg.data()), jpg.size());
      std::ofstream(stem.string() + ".txt") << FormatHpidAnnotation({190, 140, 100, 120},
                                                                    HpidFileStem(n) + ".jpg");
    }
  }
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("camrl_dataset_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

TEST(HpidNames, ParsesTheDocumentedExamples) {
  auto a = ParseHpidFileName("person01146+0+0.jpg");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->person, 1);
  EXPECT_EQ(a->series, 1);
  EXPECT_EQ(a->index, 46);
  EXPECT_EQ(a->tilt, 0);
  EXPECT_EQ(a->pan, 0);
  auto b = ParseHpidFileName("person15292+90+0.txt");
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->person, 15);
  EXPECT_EQ(b->series, 2);
  EXPECT_EQ(b->tilt, 90);
  auto c = ParseHpidFileName("person01101-60-90");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->tilt, -60);
  EXPECT_EQ(c->pan, -90);
  EXPECT_EQ(HpidFileStem(*c), "person01101-60-90");
}

TEST(HpidNames, PoseIndexRoundTripsOverAll93Poses) {
  for (int i = 0; i < kPosesPerSeries; ++i) {
    int t, p;
    HpidPoseOfIndex(i, &t, &p);
    EXPECT_EQ(HpidPoseIndex(t, p), i);
  }
  EXPECT_EQ(HpidPoseIndex(0, 0), 46);
  EXPECT_EQ(HpidPoseIndex(90, 15), -1);
  EXPECT_EQ(HpidPoseIndex(10, 0), -1);
}

TEST(HpidNames, RejectsMalformedNamesQuotingThem) {
  for (const char* bad : {"person01146+0+0x.jpg", "persn01146+0+0.jpg", "person01146 0+0.jpg",
                          "person01145+0+0.jpg", "person16146+0+0.jpg", "person01346+0+0.jpg",
                          "person01146+0+10.jpg", "person0114600.jpg", "person01192+90+15.jpg"}) {
    auto r = ParseHpidFileName(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find(bad), std::string::npos) << r.status().message();
  }
}

TEST(HpidAnnotation, ParsesAndRoundTrips) {
  auto box = ParseHpidAnnotation("person01146+0+0.jpg\n\nFace\n148\n138\n120\n121\n",
                                 "person01146+0+0.jpg");
  ASSERT_TRUE(box.ok()) << box.status().ToString();
  EXPECT_EQ(box->cx, 148);
  EXPECT_EQ(box->cy, 138);
  EXPECT_EQ(box->w, 120);
  EXPECT_EQ(box->h, 121);
  auto again = ParseHpidAnnotation(FormatHpidAnnotation(*box, "x.jpg"), "x.jpg");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->h, 121);
  EXPECT_TRUE(ParseHpidAnnotation("x.jpg\r\n\r\nFace\r\n1\r\n2\r\n3\r\n4\r\n\r\n", "x.jpg").ok());
}

TEST(HpidAnnotation, RejectsEachMalformedField) {
  EXPECT_FALSE(ParseHpidAnnotation("y.jpg\n\nFace\n1\n2\n3\n4\n", "x.jpg").ok());
  EXPECT_FALSE(ParseHpidAnnotation("x.jpg\n\nFace\n1\n2\n3\n", "x.jpg").ok());
  EXPECT_FALSE(ParseHpidAnnotation("x.jpg\n\nFace\n1\n2\nthree\n4\n", "x.jpg").ok());
  EXPECT_FALSE(ParseHpidAnnotation("x.jpg\nz\nFace\n1\n2\n3\n4\n", "x.jpg").ok());
  EXPECT_FALSE(ParseHpidAnnotation("x.jpg\n\nHead\n1\n2\n3\n4\n", "x.jpg").ok());
  EXPECT_FALSE(ParseHpidAnnotation("x.jpg\n\nFace\n1\n2\n0\n4\n", "x.jpg").ok());
  EXPECT_FALSE(ParseHpidAnnotation("x.jpg\n\nFace\n400\n2\n3\n4\n", "x.jpg").ok());
  EXPECT_FALSE(ParseHpidAnnotation("x.jpg\n\nFace\n1.5\n2\n3\n4\n", "x.jpg").ok());
}

TEST(PersonList, ParsesRangesAndListsAndFormatsThemBack) {
  auto a = ParsePersonList("01-10");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(*a, DefaultTrainPersons());
  auto b = ParsePersonList("3, 1,11-15");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*b, (std::vector<int>{1, 3, 11, 12, 13, 14, 15}));
  EXPECT_EQ(FormatPersonList(*b), "01,03,11-15");
  for (const char* bad : {"", "0", "16", "1-16", "5-3", "1,1", "a", "1--3", "-3"}) {
    EXPECT_FALSE(ParsePersonList(bad).ok()) << bad;
  }
}

TEST(LoadHpid, EmptySplitIsAClearError) {
  TempDir dir;
  WriteFlatPerson(dir.path(), 2);
  auto r = LoadHpid(dir.path().string(), DefaultTestPersons());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("empty split"), std::string::npos);
  EXPECT_NE(r.status().message().find("11-15"), std::string::npos);
  EXPECT_FALSE(LoadHpid((dir.path() / "nope").string(), {1}).ok());
}

TEST(LoadHpid, PreparesFaceAndSceneFromAFlatPerson) {
  TempDir dir;
  WriteFlatPerson(dir.path(), 2);
  auto r = LoadHpid(dir.path().string(), {1, 2, 3});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->subjects.size(), 2u);
  EXPECT_EQ(r->persons, std::vector<int>{2});
  const PoseImage* p = r->subjects[1].Find(-30, 45);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->face.size(), kFrameBytes);
  EXPECT_EQ(p->scene.size(), kSceneBytes);
  EXPECT_NEAR(p->face[0], 90, 3);
  EXPECT_NEAR(p->face[2], 150, 3);
  EXPECT_FLOAT_EQ(p->scene_box.cx, 190.f * 256 / 384);
  EXPECT_FLOAT_EQ(p->scene_box.h, 120.f * 256 / 288);
}

TEST(LoadHpid, SceneOptionKeepsOnlyTheCcsPoses) {
  TempDir dir;
  WriteFlatPerson(dir.path(), 1);
  LoadOptions opt;
  opt.scenes = ScenePoses::kCcs;
  auto r = LoadHpid(dir.path().string(), {1}, opt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->subjects[0].Find(30, -45)->scene.size(), kSceneBytes);
  EXPECT_TRUE(r->subjects[0].Find(60, 0)->scene.empty());
  EXPECT_EQ(r->subjects[0].Find(60, 0)->face.size(), kFrameBytes);
}

// Each corruption must be reported with the offending file in the message.
void ExpectRejectedNaming(const fs::path& root, const std::string& file) {
  auto r = LoadHpid(root.string(), {1});
  ASSERT_FALSE(r.ok()) << "accepted a data set with a bad " << file;
  EXPECT_NE(r.status().message().find(file), std::string::npos) << r.status().message();
}

TEST(LoadHpid, RejectsABadFileNameNamingIt) {
  TempDir dir;
  WriteFlatPerson(dir.path(), 1);
  std::ofstream((dir.path() / "Person01/person01146+0+1.jpg").string()) << "x";
  ExpectRejectedNaming(dir.path(), "person01146+0+1.jpg");
}

TEST(LoadHpid, RejectsABadAnnotationNamingIt) {
  TempDir dir;
  WriteFlatPerson(dir.path(), 1);
  std::ofstream((dir.path() / "Person01/person01230-30+0.txt").string())
      << "person01230-30+0.jpg\n\nFace\n12\nabc\n3\n4\n";
  ExpectRejectedNaming(dir.path(), "person01230-30+0.txt");
}

TEST(LoadHpid, RejectsACorruptJpegNamingIt) {
  TempDir dir;
  WriteFlatPerson(dir.path(), 1);
  std::ofstream((dir.path() / "Person01/person01157+15-30.jpg").string(), std::ios::binary)
      << "\xFF\xD8 this is not really a jpeg";
  ExpectRejectedNaming(dir.path(), "person01157+15-30.jpg");
}

TEST(LoadHpid, RejectsAMissingFileNamingIt) {
  TempDir dir;
  WriteFlatPerson(dir.path(), 1);
  fs::remove(dir.path() / "Person01/person01292+90+0.txt");
  ExpectRejectedNaming(dir.path(), "person01292+90+0.txt");
}

TEST(LoadHpid, LoadsAllRealImagesOfPersons01To10) {
  std::string root = RealHpidDir();
  if (root.empty()) GTEST_SKIP() << "real HPID not found at $CAMRL_SOURCE_DIR/../shared/hpid";
  auto t0 = std::chrono::steady_clock::now();
  std::clock_t c0 = std::clock();
  auto r = LoadHpid(root, DefaultTrainPersons());
  // Timing is reported, not asserted (performance belongs to benchmarks, not tests).
  double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->num_images(), 1860);
  std::printf("loaded 1,860 images in %.2f s wall, %.2f s CPU\n", wall, cpu);
  const PoseImage* p = r->subjects[0].Find(0, 0);
  EXPECT_EQ(p->box.cx, 148);
  EXPECT_EQ(p->box.h, 121);
  // A real photo is not flat: the face crop has contrast.
  int lo = 255, hi = 0;
  for (std::uint8_t v : p->face) { lo = std::min<int>(lo, v); hi = std::max<int>(hi, v); }
  EXPECT_GT(hi - lo, 60);
  auto test = LoadHpid(root, DefaultTestPersons());
  EXPECT_EQ(test.status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace camrl::data
