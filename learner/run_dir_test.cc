#include "learner/run_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/tb/event_file_check.h"
#include "learner/learner_core.h"
#include "learner/test_support.h"

namespace camrl::learner {
namespace {

namespace fs = std::filesystem;

class RunDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("camrl_rundir_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::remove_all(dir_);
    ASSERT_TRUE(EnsureDirectory(dir_).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }

  nn::LearnerState StateAt(std::int64_t step) {
    auto core = LearnerCore::Create(testing::TestConfig("env { kind: \"dcs\" }"));
    EXPECT_TRUE(core.ok());
    nn::LearnerState s = (*core)->Snapshot();
    s.learner_step = step;
    s.extra["marker"] = std::to_string(step);
    return s;
  }

  std::string dir_;
};

TEST_F(RunDirTest, ListsCheckpointsByStepAndIgnoresOtherFiles) {
  for (const char* name : {"ckpt-20.pb", "ckpt-3.pb", "ckpt-100.pb", "ckpt-x.pb", "best.ckpt",
                           "ckpt-5.pb.tmp", "metrics.csv"}) {
    std::ofstream(fs::path(dir_) / name) << "x";
  }
  std::vector<CheckpointFile> files = ListCheckpoints(dir_);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].step, 3);
  EXPECT_EQ(files[1].step, 20);
  EXPECT_EQ(files[2].step, 100);
  EXPECT_TRUE(ListCheckpoints(dir_ + "/absent").empty());
}

TEST_F(RunDirTest, SaveKeepsOnlyTheNewestTwo) {
  for (int step : {10, 20, 30}) ASSERT_TRUE(SaveStepCheckpoint(dir_, StateAt(step), 2).ok());
  std::vector<CheckpointFile> files = ListCheckpoints(dir_);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].step, 20);
  EXPECT_EQ(files[1].step, 30);
}

TEST_F(RunDirTest, FreshDirectoryHasNothingToResume) {
  auto r = ResumeFromNewestValid(dir_, [](const nn::LearnerState&) { return Status::Ok(); });
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->has_value());
}

TEST_F(RunDirTest, CorruptNewestFallsBackToThePreviousWithAWarning) {
  ASSERT_TRUE(SaveStepCheckpoint(dir_, StateAt(10), 2).ok());
  ASSERT_TRUE(SaveStepCheckpoint(dir_, StateAt(20), 2).ok());
  {
    // Flip bytes in the middle of the newest file.
    const std::string newest = (fs::path(dir_) / "ckpt-20.pb").string();
    std::fstream f(newest, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(newest) / 2));
    f.write("\xde\xad\xbe\xef", 4);
  }
  std::int64_t applied = -1;
  auto r = ResumeFromNewestValid(dir_, [&](const nn::LearnerState& s) {
    applied = s.learner_step;
    return Status::Ok();
  });
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->has_value());
  EXPECT_EQ((*r)->state.learner_step, 10);
  EXPECT_EQ((*r)->state.extra.at("marker"), "10");
  EXPECT_EQ(applied, 10);
  ASSERT_EQ((*r)->warnings.size(), 1u);
  EXPECT_NE((*r)->warnings[0].find("ckpt-20.pb"), std::string::npos);
}

TEST_F(RunDirTest, CheckpointsThatDoNotApplyAreSkippedAndNoneUsableIsAnError) {
  ASSERT_TRUE(SaveStepCheckpoint(dir_, StateAt(10), 2).ok());
  ASSERT_TRUE(SaveStepCheckpoint(dir_, StateAt(20), 2).ok());
  auto r = ResumeFromNewestValid(
      dir_, [](const nn::LearnerState&) { return InvalidArgumentError("architecture mismatch"); });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(r.status().message().find("architecture mismatch"), std::string::npos);
  EXPECT_NE(r.status().message().find("ckpt-10.pb"), std::string::npos);
}

TEST_F(RunDirTest, CountLearnerLifeCountsStartsAndReplacesAGarbledCount) {
  std::string warning;
  EXPECT_EQ(CountLearnerLife(dir_, &warning).value(), 1u);
  EXPECT_EQ(CountLearnerLife(dir_, &warning).value(), 2u);
  EXPECT_TRUE(warning.empty());
  for (const char* bad : {"x7", "", "-3", "99999999999999999999", "5 6"}) {
    std::ofstream(fs::path(dir_) / "learner.lives") << bad;
    warning.clear();
    EXPECT_EQ(CountLearnerLife(dir_, &warning).value(), 1u) << bad;
    EXPECT_NE(warning.find("learner.lives: not a count"), std::string::npos) << bad;
  }
}

TEST_F(RunDirTest, MetricsCsvWritesTheHeaderOnceAcrossReopens) {
  const std::string path = (fs::path(dir_) / "metrics.csv").string();
  {
    auto m = MetricsCsv::Open(path);
    ASSERT_TRUE(m.ok());
    MetricsCsv::Row row;
    row.update = 100;
    row.env_steps = 132;
    row.loss = 0.5;
    row.wall_s = 10.25;
    ASSERT_TRUE(m->Append(row).ok());
  }
  {
    auto m = MetricsCsv::Open(path);
    ASSERT_TRUE(m.ok());
    MetricsCsv::Row row;
    row.update = 200;
    row.has_eval = true;
    row.eval_score = 12.5;
    row.eval_a = 5;
    row.eval_b = 7.5;
    row.eval_mean_episode_reward = 31.25;
    row.wall_s = 2;  // the resumed learner's own clock
    ASSERT_TRUE(m->Append(row).ok());
  }
  std::ifstream in(path);
  std::string l1, l2, l3, l4;
  std::getline(in, l1);
  std::getline(in, l2);
  std::getline(in, l3);
  EXPECT_FALSE(std::getline(in, l4));
  EXPECT_EQ(l1, MetricsCsv::Header());
  EXPECT_EQ(l2.rfind("100,132,0.5,", 0), 0u) << l2;
  EXPECT_NE(l2.find(",,,,"), std::string::npos) << l2;  // no eval on this row
  EXPECT_NE(l3.find("12.5000,5.0000,7.5000"), std::string::npos) << l3;
  // The episode reward is the last column, empty on rows without an evaluation.
  EXPECT_EQ(l2.back(), ',') << l2;
  EXPECT_EQ(l3.substr(l3.size() - 8), ",31.2500") << l3;
  // wall_s goes on from the previous attempt's last row: 10.25 + 2.
  EXPECT_NE(l2.find(",10.250,"), std::string::npos) << l2;
  EXPECT_NE(l3.find(",12.250,"), std::string::npos) << l3;
}

TEST_F(RunDirTest, MetricsCsvAlsoWritesEveryRowAsTensorBoardEvents) {
  {
    auto m = MetricsCsv::Open((fs::path(dir_) / "metrics.csv").string());
    ASSERT_TRUE(m.ok());
    MetricsCsv::Row row;
    row.update = 100;
    row.loss = 0.5;  // mean_q, updates_per_s and env_steps are 0: written all the same
    ASSERT_TRUE(m->Append(row).ok());
    row.update = 200;
    row.has_eval = true;
    row.eval_a = 5;  // eval_score, eval_b, ... 0
    ASSERT_TRUE(m->Append(row).ok());
    row.update = 250;  // an evaluation with no update since the previous row
    row.has_train = false;
    row.eval_a = 0;
    ASSERT_TRUE(m->Append(row).ok());
  }
  std::vector<std::string> events;
  for (const auto& e : fs::directory_iterator(dir_)) {
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) events.push_back(e.path().string());
  }
  ASSERT_EQ(events.size(), 1u);
  std::ifstream in(events[0], std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto records = tb::ParseRecords(bytes);
  ASSERT_TRUE(records.ok()) << records.status().ToString();
  ASSERT_EQ(records->size(), 4u);  // file_version + one per row
  EXPECT_NE((*records)[1].find("train/loss"), std::string::npos);
  EXPECT_EQ((*records)[1].find("eval/a"), std::string::npos);
  EXPECT_NE((*records)[2].find("eval/a"), std::string::npos);
  EXPECT_EQ((*records)[3].find("train/"), std::string::npos);
  for (std::size_t i = 1; i < records->size(); ++i) {
    auto wire = tb::DecodeEventWire((*records)[i]);
    ASSERT_TRUE(wire.ok()) << wire.status().ToString();
    for (const tb::WireValue& v : wire->values) EXPECT_TRUE(v.has_simple_value) << i << " " << v.tag;
  }

  // Every cell of the CSV is a value of the events, zeros included (4 + 9 + 5 of them).
  auto want = tb::ExpectedFromMetricsCsv((fs::path(dir_) / "metrics.csv").string());
  ASSERT_TRUE(want.ok()) << want.status().ToString();
  EXPECT_EQ(want->size(), 4u + 9u + 5u);
  auto got = tb::ReadEventScalars(dir_);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  const std::vector<std::string> problems = tb::CompareScalars(*want, *got);
  EXPECT_TRUE(problems.empty()) << ::testing::PrintToString(problems);
  std::ifstream csv((fs::path(dir_) / "metrics.csv").string());
  std::string line;
  for (int i = 0; i < 4; ++i) std::getline(csv, line);
  EXPECT_EQ(line.rfind("250,,,,,", 0), 0u) << line;  // no train columns
}

}  // namespace
}  // namespace camrl::learner
