// The codecs against OpenCV's own image-file module (which camrl's binary no longer links):
// the same pixels decoded, the same JPEG bytes encoded, on the synthetic set's pictures and
// on the real database's when it is beside the checkout; and clear errors on bad files.
#include "common/image/image_codec.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/data/dataset.h"
#include "common/data/synth.h"

namespace camrl::image {
namespace {
namespace fs = std::filesystem;

cv::Mat SynthPicture(int person, int tilt, int pan) {
  data::SynthImage img = data::RenderSyntheticPose(/*seed=*/1, person, /*series=*/1, tilt, pan);
  return cv::Mat(data::kHpidHeight, data::kHpidWidth, CV_8UC3, img.bgr.data()).clone();
}

std::string OpenCvJpeg(const cv::Mat& m, int quality) {
  std::vector<uchar> out;
  EXPECT_TRUE(cv::imencode(".jpg", m, out, {cv::IMWRITE_JPEG_QUALITY, quality}));
  return std::string(out.begin(), out.end());
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(ImageCodec, JpegBytesAndPixelsMatchOpenCv) {
  int checked = 0;
  for (int person : {1, 7, 13}) {
    for (int quality : {50, 92, 95}) {
      cv::Mat picture = SynthPicture(person, 15, -30);
      auto ours = EncodeJpeg(picture, quality);
      ASSERT_TRUE(ours.ok()) << ours.status().ToString();
      ASSERT_EQ(*ours, OpenCvJpeg(picture, quality)) << "person " << person << " q" << quality;
      auto decoded = DecodeImage(*ours, "synthetic");
      ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
      std::vector<uchar> raw(ours->begin(), ours->end());
      EXPECT_TRUE(SamePixels(*decoded, cv::imdecode(raw, cv::IMREAD_COLOR)));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 9);
}

TEST(ImageCodec, GreyJpegMatchesOpenCv) {
  cv::Mat grey;
  cv::cvtColor(SynthPicture(2, 0, 0), grey, cv::COLOR_BGR2GRAY);
  auto ours = EncodeJpeg(grey, 90);
  ASSERT_TRUE(ours.ok());
  EXPECT_EQ(*ours, OpenCvJpeg(grey, 90));
  auto decoded = DecodeImage(*ours, "grey");
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded->type(), CV_8UC3);  // grey files decode to three channels, as IMREAD_COLOR
  std::vector<uchar> raw(ours->begin(), ours->end());
  EXPECT_TRUE(SamePixels(*decoded, cv::imdecode(raw, cv::IMREAD_COLOR)));
}

TEST(ImageCodec, RealDatabasePicturesDecodeAsOpenCvDecodesThem) {
  const char* src = std::getenv("CAMRL_SOURCE_DIR");
  const fs::path root = fs::path(src ? src : ".") / ".." / "shared" / "hpid";
  if (!fs::is_directory(root / "Person01")) GTEST_SKIP() << "real HPID not found at " << root;
  int checked = 0;
  for (const auto& person : fs::directory_iterator(root)) {
    if (!person.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(person.path())) {
      if (f.path().extension() != ".jpg") continue;
      auto ours = ReadImage(f.path().string());
      ASSERT_TRUE(ours.ok()) << ours.status().ToString();
      ASSERT_TRUE(SamePixels(*ours, cv::imread(f.path().string(), cv::IMREAD_COLOR))) << f.path();
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);  // every picture of every person present
}

TEST(ImageCodec, PngRoundTripsAndOpenCvReadsIt) {
  const fs::path dir = fs::path(::testing::TempDir()) / "image_codec_png";
  fs::create_directories(dir);
  cv::Mat picture = SynthPicture(3, -15, 45);
  const std::string path = (dir / "p.PNG").string();
  ASSERT_TRUE(WriteImage(path, picture).ok());
  EXPECT_TRUE(SamePixels(cv::imread(path, cv::IMREAD_COLOR), picture));
  auto back = ReadImage(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(SamePixels(*back, picture));

  // A PNG OpenCV wrote (its own zlib settings) reads back the same.
  const std::string theirs = (dir / "theirs.png").string();
  ASSERT_TRUE(cv::imwrite(theirs, picture));
  auto read = ReadImage(theirs);
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(SamePixels(*read, picture));

  // Grey and BGRA encode too; BGRA reads back as its colour channels when opaque.
  cv::Mat grey(10, 7, CV_8UC1, cv::Scalar(77)), bgra;
  auto g = EncodePng(grey);
  ASSERT_TRUE(g.ok());
  auto gd = DecodeImage(*g, "grey");
  ASSERT_TRUE(gd.ok());
  EXPECT_TRUE(SamePixels(*gd, cv::Mat(10, 7, CV_8UC3, cv::Scalar(77, 77, 77))));
  cv::cvtColor(picture, bgra, cv::COLOR_BGR2BGRA);
  auto a = EncodePng(bgra);
  ASSERT_TRUE(a.ok());
  auto ad = DecodeImage(*a, "bgra");
  ASSERT_TRUE(ad.ok());
  EXPECT_TRUE(SamePixels(*ad, picture));
}

TEST(ImageCodec, WriteImageByExtension) {
  const fs::path dir = fs::path(::testing::TempDir()) / "image_codec_ext";
  fs::create_directories(dir);
  cv::Mat picture = SynthPicture(4, 0, 15);
  ASSERT_TRUE(WriteImage((dir / "a.jpeg").string(), picture).ok());
  auto jpg = ReadImage((dir / "a.jpeg").string());
  ASSERT_TRUE(jpg.ok());
  EXPECT_LT(cv::norm(*jpg, picture, cv::NORM_L1) / picture.total() / 3, 3.0);  // lossy, close
  Status bad = WriteImage((dir / "a.bmp").string(), picture);
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find(".png or .jpg"), std::string::npos) << bad.message();
  Status nowhere = WriteImage((dir / "missing" / "a.png").string(), picture);
  EXPECT_EQ(nowhere.code(), StatusCode::kUnavailable);
  EXPECT_NE(nowhere.message().find("missing/a.png"), std::string::npos) << nowhere.message();
  EXPECT_EQ(EncodeJpeg(cv::Mat(), 90).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeJpeg(picture, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodePng(cv::Mat(3, 3, CV_32FC1)).status().code(), StatusCode::kInvalidArgument);
}

TEST(ImageCodec, BadFilesGiveDataLossNamingTheFile) {
  auto good = EncodeJpeg(SynthPicture(5, 0, 0), 92);
  ASSERT_TRUE(good.ok());
  auto png = EncodePng(SynthPicture(5, 0, 0));
  ASSERT_TRUE(png.ok());
  std::mt19937 rng(7);
  std::string noise(5000, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  std::string corrupt = *good;
  for (size_t i = corrupt.size() / 2; i < corrupt.size() / 2 + 400; ++i) corrupt[i] = static_cast<char>(rng());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"empty", ""},
      {"noise", noise},
      {"truncated jpeg", good->substr(0, good->size() / 3)},
      {"jpeg header only", good->substr(0, 3)},
      {"corrupt jpeg", corrupt},
      {"truncated png", png->substr(0, png->size() / 2)},
      {"png signature only", png->substr(0, 8)},
  };
  for (const auto& [name, bytes] : cases) {
    auto r = DecodeImage(bytes, "file-" + name);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(r.status().code(), StatusCode::kDataLoss) << name;
    EXPECT_NE(r.status().message().find("file-" + name), std::string::npos) << r.status().message();
  }
  EXPECT_EQ(ReadImage("/nonexistent/x.jpg").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace camrl::image
