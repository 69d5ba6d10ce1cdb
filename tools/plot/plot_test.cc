#include "tools/plot/plot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

namespace camrl::tb {
namespace {

namespace fs = std::filesystem;

const char* kHeader =
    "update,env_steps,loss,mean_q,updates_per_s,eval_score,eval_a,eval_b,eval_mean_final_error,wall_s\n";

std::string Csv() {
  return std::string(kHeader) +
         "100,660,2.39576,3.89675,0.00,,,,,0.910\n"
         "200,760,0.542766,1.63278,111.41,,,,,1.793\n"
         "200,760,0.5,1.6,111.41,18.69,8.28,10.41,0.067,1.9\n"
         "300,860,0.0304918,1.52929,109.31,,,,,2.815\n"
         "400,960,0.0213301,1.39977,97.91,12.0,4.5,7.5,0.02,3.831\n";
}

TEST(ParseMetricsCsvTest, SplitsTrainingAndEvaluationRows) {
  auto s = ParseMetricsCsv(Csv(), "m.csv");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  // The evaluation row at 400 has its interval's means; the one at 200 repeats an update
  // already plotted (an older file's separate evaluation row), so only its eval counts.
  ASSERT_EQ(s->update.size(), 4u);
  EXPECT_DOUBLE_EQ(s->loss[0], 2.39576);
  EXPECT_DOUBLE_EQ(s->loss[1], 0.542766);
  EXPECT_DOUBLE_EQ(s->update[2], 300);
  EXPECT_DOUBLE_EQ(s->mean_q[2], 1.52929);
  EXPECT_DOUBLE_EQ(s->update[3], 400);
  EXPECT_DOUBLE_EQ(s->loss[3], 0.0213301);
  ASSERT_EQ(s->eval_update.size(), 2u);
  EXPECT_DOUBLE_EQ(s->eval_update[1], 400);
  EXPECT_DOUBLE_EQ(s->eval_a[0], 8.28);
  EXPECT_DOUBLE_EQ(s->eval_b[1], 7.5);
}

TEST(ParseMetricsCsvTest, UsesEvaluationRowsForLossWhenThereAreNoOthers) {
  auto s = ParseMetricsCsv(std::string(kHeader) + "500,1,0.25,2,0,9,3,4,0.1,1\n", "m.csv");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->update.size(), 1u);
  EXPECT_DOUBLE_EQ(s->loss[0], 0.25);
  EXPECT_EQ(s->eval_a.size(), 1u);
}

TEST(ParseMetricsCsvTest, AnEvaluationRowWithoutTrainColumnsAddsOnlyAnEvaluation) {
  auto s = ParseMetricsCsv(std::string(kHeader) + "100,1,0.5,1,0,,,,,1\n150,,,,,9,3,4,0.1,2\n", "m.csv");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->update.size(), 1u);
  EXPECT_DOUBLE_EQ(s->loss[0], 0.5);
  ASSERT_EQ(s->eval_a.size(), 1u);
  EXPECT_DOUBLE_EQ(s->eval_a[0], 3);
}

TEST(ParseMetricsCsvTest, NamesTheLineAndColumnOfABadNumber) {
  auto s = ParseMetricsCsv(std::string(kHeader) + "100,1,0.5,1,0,,,,,1\n200,1,abc,1,0,,,,,1\n", "m.csv");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message(), "m.csv:3: column 'loss': 'abc' is not a number");
}

TEST(ParseMetricsCsvTest, RejectsMissingColumnsWrongFieldCountsAndEmptyFiles) {
  EXPECT_NE(ParseMetricsCsv("update,loss\n1,2\n", "m.csv").status().message().find("no column 'mean_q'"),
            std::string::npos);
  EXPECT_NE(ParseMetricsCsv(std::string(kHeader) + "1,2,3\n", "m.csv").status().message().find("3 fields"),
            std::string::npos);
  EXPECT_FALSE(ParseMetricsCsv("", "m.csv").ok());
  EXPECT_NE(ParseMetricsCsv(kHeader, "m.csv").status().message().find("no data rows"), std::string::npos);
}

TEST(ReadMetricsCsvTest, MissingFileIsNotFoundNamingThePath) {
  auto s = ReadMetricsCsv("/nonexistent/run/metrics.csv");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("/nonexistent/run/metrics.csv"), std::string::npos);
}

TEST(WritePlotPngTest, DrawsCurvesInTheirColoursIntoAReadablePng) {
  auto s = ParseMetricsCsv(Csv(), "m.csv");
  ASSERT_TRUE(s.ok());
  const std::string path =
      (fs::temp_directory_path() / ("camrl_plot_" + std::to_string(::getpid()) + ".png")).string();
  ASSERT_TRUE(WritePlotPng(*s, "test run", path).ok());
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  fs::remove(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1000);
  // Each curve colour appears (loss blue-ish, mean Q green, eval_a red); the legend swatch
  // alone is under 50 pixels, so eval_a needs its curve too.
  int loss_px = 0, q_px = 0, a_px = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      loss_px += p == cv::Vec3b(200, 80, 0);
      q_px += p == cv::Vec3b(0, 140, 0);
      a_px += p == cv::Vec3b(0, 0, 220);
    }
  }
  EXPECT_GT(loss_px, 50);
  EXPECT_GT(q_px, 50);
  EXPECT_GT(a_px, 60);
}

// A panel with more legend entries than one line holds wraps them into rows: every entry's
// swatch is drawn (in its own colour; the palette has 12), none is pushed off the image.
TEST(WritePanelsPngTest, ACrowdedLegendWrapsAndKeepsEveryEntry) {
  PlotPanel panel{"twelve runs", {}, false};
  panel.curves.push_back({"", {0, 1, 2}, {1, 2, 3}, -1});  // the only curve with points
  for (int k = 1; k < 12; ++k) {
    panel.curves.push_back({"ccs-ddpg-hint-code-s" + std::to_string(k) + "-r3", {}, {}, -1});
  }
  const std::string path =
      (fs::temp_directory_path() / ("camrl_legend_" + std::to_string(::getpid()) + ".png")).string();
  ASSERT_TRUE(WritePanelsPng({panel}, "a title long enough to need a smaller font to fit in the "
                                      "figure's width of one thousand pixels, which it would overrun",
                             path)
                  .ok());
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  fs::remove(path);
  ASSERT_FALSE(img.empty());
  const cv::Vec3b palette[] = {{220, 0, 160}, {200, 80, 0},   {0, 140, 0},    {0, 140, 200},
                               {120, 120, 0}, {90, 90, 90},   {0, 90, 160},   {160, 0, 0},
                               {0, 200, 120}, {150, 60, 200}, {40, 40, 130}};  // entries 1-11
  for (const cv::Vec3b& colour : palette) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) n += img.at<cv::Vec3b>(y, x) == colour;
    }
    EXPECT_GE(n, 30) << "legend swatch of colour " << colour;
  }
}

TEST(ParseMetricsCsvTest, ReadsTheOptionalFinalErrorAndEpisodeRewardColumns) {
  const std::string header =
      "update,loss,mean_q,eval_a,eval_b,eval_mean_final_error,eval_mean_episode_reward\n";
  auto s = ParseMetricsCsv(header + "100,1,2,,,,\n200,1,2,3,4,0.05,31.5\n", "m.csv");
  ASSERT_TRUE(s.ok()) << s.status().message();
  ASSERT_EQ(s->eval_update.size(), 1u);
  EXPECT_DOUBLE_EQ(s->eval_final_error[0], 0.05);
  EXPECT_DOUBLE_EQ(s->eval_episode_reward[0], 31.5);
  // Without the columns the values are NaN, not zero.
  auto old = ParseMetricsCsv(Csv(), "m.csv");
  ASSERT_TRUE(old.ok());
  EXPECT_TRUE(std::isnan(old->eval_episode_reward[0]));
}

TEST(WritePanelsPngTest, OnePanelPerEntryWithExplicitColoursAndNaNsDropped) {
  PlotPanel p{"two curves", {{"a", {0, 1, 2, 3}, {1, NAN, 3, 4}, 0x0000dc}, {"b", {0, 3}, {4, 1}, 0x00dc00}}};
  const std::string path =
      (fs::temp_directory_path() / ("camrl_panels_" + std::to_string(::getpid()) + ".png")).string();
  ASSERT_TRUE(WritePanelsPng({p, p}, "fig", path).ok());
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  fs::remove(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.rows, 36 + 2 * 300);
  int red = 0, green = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      red += img.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 0xdc);
      green += img.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0xdc, 0);
    }
  }
  EXPECT_GT(red, 100);
  EXPECT_GT(green, 100);
  EXPECT_FALSE(WritePanelsPng({}, "fig", path).ok());
}

TEST(WritePlotPngTest, UnwritablePathIsAnError) {
  auto s = ParseMetricsCsv(Csv(), "m.csv");
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(WritePlotPng(*s, "t", "/nonexistent/dir/out.png").ok());
}

const char* kServices =
    "wall_s,role,id,key,value\n"
    "10.000,replay,0,chunks_staged,3\n"
    "10.000,actor,0,steps_per_s,40\n"
    "10.000,actor,1,steps_per_s,44\n"
    "20.000,learner,0,updates,1500\n"
    "20.000,replay,0,chunks_staged,17\n"
    "20.000,actor,1,steps_per_s,38.5\n"
    "30.000,replay,0,chunks_staged,12\n"
    "30.000,learner,0,updates,2700\n";

TEST(ParseServicesCsvTest, GroupsByKeyAndServiceAndPlacesEachRowAtTheLearnersCount) {
  auto s = ParseServicesCsv(kServices, "s.csv");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->has_learner);
  ASSERT_EQ(s->by_key.size(), 3u);
  const auto& staged = s->by_key.at("replay/chunks_staged").at(0);
  EXPECT_EQ(staged.value, (std::vector<double>{3, 17, 12}));
  // Before the first learner row: 0; at its tick: that count; a later tick: its own count.
  EXPECT_EQ(staged.updates, (std::vector<double>{0, 1500, 2700}));
  const auto& actors = s->by_key.at("actor/steps_per_s");
  ASSERT_EQ(actors.size(), 2u);
  EXPECT_EQ(actors.at(1).value, (std::vector<double>{44, 38.5}));
  EXPECT_EQ(actors.at(1).updates, (std::vector<double>{0, 1500}));
}

TEST(ParseServicesCsvTest, NamesTheLineOfABadRowAndRejectsAWrongHeader) {
  auto bad = ParseServicesCsv(std::string(kServices) + "40.0,replay,0,size,many\n", "s.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("s.csv:10: column 'value': 'many'"), std::string::npos)
      << bad.status().ToString();
  auto id = ParseServicesCsv(std::string(kServices) + "40.0,actor,-1,size,1\n", "s.csv");
  EXPECT_NE(id.status().message().find("s.csv:10: column 'id'"), std::string::npos) << id.status().ToString();
  auto fields = ParseServicesCsv(std::string(kServices) + "40.0,actor,1\n", "s.csv");
  EXPECT_NE(fields.status().message().find("has 3 fields"), std::string::npos);
  auto header = ParseServicesCsv("update,loss\n1,2\n", "s.csv");
  EXPECT_NE(header.status().message().find("s.csv:1: header"), std::string::npos);
  EXPECT_FALSE(ParseServicesCsv("wall_s,role,id,key,value\n", "s.csv").ok());
}

TEST(WriteServicesPngTest, DrawsThePanelsAndNamesAMissingKey) {
  auto s = ParseServicesCsv(kServices, "s.csv");
  ASSERT_TRUE(s.ok());
  const std::string path =
      (fs::temp_directory_path() / ("camrl_services_plot_" + std::to_string(::getpid()) + ".png")).string();
  ASSERT_TRUE(WriteServicesPng(*s, {"replay/chunks_staged", "actor/steps_per_s"}, "t", path).ok());
  const cv::Mat img = cv::imread(path);
  fs::remove(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.rows, 36 + 2 * 300);  // two panels
  Status missing = WriteServicesPng(*s, {"replay/nope"}, "t", path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("'replay/nope'"), std::string::npos) << missing.ToString();
  EXPECT_NE(missing.message().find("replay/chunks_staged"), std::string::npos) << missing.ToString();
  EXPECT_FALSE(fs::exists(path));
}

TEST(ReadServicesCsvTest, MissingFileIsNotFound) {
  EXPECT_EQ(ReadServicesCsv("/nonexistent/services.csv").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace camrl::tb
