// `camrl clips` and `camrl control --truth / --suite` end to end through bin/camrl: the suite
// is written from the synthetic set's held-out persons 11-15, every clip is scored, and the
// oracle (which steers by the truth) scores better than Stay on every clip, so a scoring that
// ignored the truth or the window would fail. A learned agent's quality is not asserted.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "tools/render/clip_suite.h"
#include "tools/render/image_files.h"
#include "tools/render/test_support.h"

namespace camrl::render {
namespace {

struct Row {
  double agent_px = 0, agent_widths = 0, agent_zoom = 0, stay_px = 0, stay_widths = 0, stay_zoom = 0;
};

// The table rows of `camrl control --suite`, by clip name.
std::map<std::string, Row> ParseSuiteTable(const std::string& output) {
  std::map<std::string, Row> rows;
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| ", 0) != 0 || line.find("---") != std::string::npos) continue;
    std::vector<std::string> cells;
    std::stringstream ls(line.substr(1));
    std::string cell;
    while (std::getline(ls, cell, '|')) cells.push_back(cell);
    if (cells.size() < 8 || cells[0].find("clip") != std::string::npos || cells[0].find("median") != std::string::npos) {
      continue;
    }
    Row r;
    double* v[6] = {&r.agent_px, &r.agent_widths, &r.agent_zoom, &r.stay_px, &r.stay_widths, &r.stay_zoom};
    for (int i = 0; i < 6; ++i) *v[i] = std::atof(cells[2 + i].c_str());
    std::string name = cells[0];
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    rows[name] = r;
  }
  return rows;
}

class ClipsCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir("clips"));
    auto r = testing::RunCamrl("clips --data " + *dir_ + "/data --synthetic --frames 60 --out " + *dir_ + "/suite",
                               *dir_ + "/clips.log");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
};
std::string* ClipsCommand::dir_ = nullptr;

TEST_F(ClipsCommand, WritesSixClipsOfHeldOutPersonsWithTheirTruth) {
  int clips = 0;
  for (const auto& entry : std::filesystem::directory_iterator(*dir_ + "/suite")) {
    const std::string name = entry.path().filename().string();
    EXPECT_NE(name.find("_p1"), std::string::npos) << name << ": not one of persons 11-15";
    EXPECT_EQ(CountVideoFrames(entry.path().string() + "/clip.avi"), 60) << name;
    auto truth = ReadTruthCsv(entry.path().string() + "/truth.csv");
    ASSERT_TRUE(truth.ok()) << truth.status().message();
    EXPECT_EQ(truth->size(), 60u);
    ++clips;
  }
  EXPECT_EQ(clips, 6);
}

TEST_F(ClipsCommand, SuiteScoresEveryClipAndTheOracleBeatsStay) {
  auto r = testing::RunCamrl("control --suite " + *dir_ + "/suite --agent oracle --env ccs", *dir_ + "/oracle.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  const auto rows = ParseSuiteTable(r.output);
  ASSERT_EQ(rows.size(), 6u) << r.output;
  for (const auto& [name, row] : rows) {
    // Stay never zooms from its 192 start: 96 px off the target on every frame.
    EXPECT_DOUBLE_EQ(row.stay_zoom, 96) << name;
    EXPECT_LT(row.agent_zoom, row.stay_zoom) << name;
    EXPECT_LT(row.agent_px, row.stay_px) << name;
    EXPECT_LT(row.agent_widths, row.stay_widths) << name;
  }
}

TEST_F(ClipsCommand, LearnedAgentRunsOnTheSuite) {
  auto r = testing::RunCamrl("control --suite " + *dir_ + "/suite --checkpoint " +
                                 testing::SourcePath("tests/data/ccs_cont_hint_g01_synth.ckpt"),
                             *dir_ + "/ddpg.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  EXPECT_EQ(ParseSuiteTable(r.output).size(), 6u) << r.output;
}

TEST_F(ClipsCommand, TruthOfOneClipGivesItsFiguresAndErrorColumns) {
  std::string clip;
  for (const auto& entry : std::filesystem::directory_iterator(*dir_ + "/suite")) clip = entry.path().string();
  const std::string track = *dir_ + "/track.csv";
  auto r = testing::RunCamrl("control --agent stay --env ccs-cont --video " + clip + "/clip.avi --out " + *dir_ +
                                 "/stay.avi --truth " + clip + "/truth.csv --track " + track,
                             *dir_ + "/one.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("position error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("zoom error 96.0 px"), std::string::npos) << r.output;
  auto rows = testing::ReadCsvRows(track);
  ASSERT_EQ(rows.size(), 60u);
  ASSERT_EQ(rows[0].size(), 12u);  // the window, the truth and the two errors
  EXPECT_DOUBLE_EQ(rows[0][11], 96);
  // Stay's window centre is the frame centre, (480, 270) in video pixels.
  EXPECT_NEAR(rows[5][10], std::abs(480 - rows[5][7]) + std::abs(270 - rows[5][8]), 0.02);

  auto no_truth = testing::RunCamrl("control --agent oracle --env ccs --video " + clip + "/clip.avi --out " +
                                        *dir_ + "/o.avi",
                                    *dir_ + "/two.log");
  EXPECT_EQ(no_truth.exit_code, 1);
  EXPECT_NE(no_truth.output.find("--truth"), std::string::npos) << no_truth.output;
  auto empty = testing::RunCamrl("control --agent stay --suite " + *dir_ + "/data", *dir_ + "/three.log");
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_NE(empty.output.find("no clips"), std::string::npos) << empty.output;
}

}  // namespace
}  // namespace camrl::render
