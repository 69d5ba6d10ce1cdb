#include "learner/learner_service.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/tb/event_file_check.h"
#include "learner/test_support.h"

namespace camrl::learner {
namespace {

namespace fs = std::filesystem;
using testing::LocalReplaySource;
using testing::RecordingLink;

constexpr char kConfig[] =
    "name: \"svc\" env { kind: \"dcs\" } "
    "learner { batch: 8 total_updates: 60 eval_every: 20 eval_episodes: 10 "
    "checkpoint_every: 25 publish_weights_every: 1 }";

class LearnerServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("camrl_service_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<LearnerService> MakeService(const std::string& config_text,
                                              const std::atomic<bool>* interrupted = nullptr,
                                              std::shared_ptr<const env::EnvData> val = nullptr) {
    Splits splits;
    splits.train = env::testing::MakeTestEnvData(2);
    splits.test = env::testing::MakeTestEnvData(1);
    splits.train_persons = "01-02";
    splits.test_persons = "03";
    if (val != nullptr) {
      splits.val = std::move(val);
      splits.val_persons = "03-04";
    }
    ServiceOptions o;
    o.run_dir = dir_;
    o.quiet = true;
    o.metrics_every = 10;
    o.eval_batch = 10;
    o.interrupted = interrupted;
    auto s = LearnerService::Create(testing::TestConfig(config_text), std::move(splits), o);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(s).value() : nullptr;
  }

  // A first life of the learner in dir_, interrupted after `updates` updates (it saves a
  // checkpoint as it stops); returns the weights versions it published.
  std::vector<std::uint64_t> RunFirstLifeInterruptedAfter(int updates) {
    std::atomic<bool> interrupted{false};
    auto service = MakeService(kConfig, &interrupted);
    if (service == nullptr) return {};
    LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 5);
    source.InterruptAfter(updates, &interrupted);
    RecordingLink link;
    EXPECT_TRUE(service->Run(&source, &link).ok());
    return link.versions;
  }

  // The next life of the learner in dir_ (resuming from its newest checkpoint, if any),
  // run to total_updates on a fresh source.
  struct Life {
    bool ok = false;
    RunOutcome outcome = RunOutcome::kStopped;
    std::int64_t step = 0;
    std::int64_t served = 0;
    std::vector<std::uint64_t> versions;
  };
  Life RunNextLife() {
    Life life;
    std::atomic<bool> interrupted{false};
    auto service = MakeService(kConfig, &interrupted);
    if (service == nullptr) return life;
    LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 6);
    RecordingLink link;
    auto outcome = service->Run(&source, &link);
    EXPECT_TRUE(outcome.ok()) << outcome.status().ToString();
    if (!outcome.ok()) return life;
    life.ok = true;
    life.outcome = *outcome;
    life.step = service->core().step();
    life.served = source.served();
    life.versions = link.versions;
    return life;
  }

  // Every value of metrics.csv against the run directory's TensorBoard events (read down
  // to the wire): the same values, zeros included, and one per tag and step.
  void ExpectEventsMatchMetricsCsv() {
    auto want = tb::ExpectedFromMetricsCsv((fs::path(dir_) / "metrics.csv").string());
    ASSERT_TRUE(want.ok()) << want.status().ToString();
    auto got = tb::ReadEventScalars(dir_);
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    EXPECT_EQ(got->size(), want->size());
    const std::vector<std::string> problems = tb::CompareScalars(*want, *got);
    EXPECT_TRUE(problems.empty()) << ::testing::PrintToString(problems);
  }

  // The update column of metrics.csv.
  std::vector<std::int64_t> MetricsUpdates() {
    std::ifstream in(fs::path(dir_) / "metrics.csv");
    std::vector<std::int64_t> updates;
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) updates.push_back(std::stoll(line.substr(0, line.find(','))));
    return updates;
  }

  int CountLines(const std::string& name) {
    std::ifstream in(fs::path(dir_) / name);
    int n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  }

  std::string dir_;
};

TEST_F(LearnerServiceTest, TrainsToTotalUpdatesAndWritesTheRunDirectory) {
  auto service = MakeService(kConfig);
  ASSERT_NE(service, nullptr);
  LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 5);
  RecordingLink link;
  auto outcome = service->Run(&source, &link);
  ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
  EXPECT_EQ(*outcome, RunOutcome::kFinished);
  EXPECT_EQ(service->core().step(), 60);

  // Weights: version 1 before any update, then one per update.
  ASSERT_EQ(link.versions.size(), 61u);
  for (std::size_t i = 0; i < link.versions.size(); ++i) EXPECT_EQ(link.versions[i], i + 1);
  EXPECT_EQ(link.last_hash, service->core().architecture_hash());
  auto info = checkpoint::PeekWeights(
      std::string_view(reinterpret_cast<const char*>(link.last_payload.data()), link.last_payload.size()));
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->version, 61);
  EXPECT_EQ(info->learner_step, 60);

  EXPECT_TRUE(link.stop);
  EXPECT_EQ(link.stop_reason, "learner finished");
  EXPECT_GT(link.stats_published, 0);

  for (const char* f : {"config.pbtxt", "metrics.csv", "best.ckpt", "eval.md", "eval.json",
                        "ckpt-50.pb", "ckpt-60.pb"}) {
    EXPECT_TRUE(fs::exists(fs::path(dir_) / f)) << f;
  }
  EXPECT_FALSE(fs::exists(fs::path(dir_) / "ckpt-25.pb"));  // only the newest 2 kept
  // Header + 6 interval rows; the evaluations at 20, 40 and 60 are in their interval's row
  // (with the interval's mean loss and Q), not rows of their own.
  EXPECT_EQ(CountLines("metrics.csv"), 1 + 6);
  EXPECT_EQ(MetricsUpdates(), (std::vector<std::int64_t>{10, 20, 30, 40, 50, 60}));
  ExpectEventsMatchMetricsCsv();

  std::ifstream in(fs::path(dir_) / "eval.json");
  auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["best_update"], service->best_update());
  EXPECT_TRUE(j["learned"]["train"].contains("tilt_error_deg"));
  EXPECT_TRUE(j["learned"]["test"].contains("pan_error_deg"));
  EXPECT_TRUE(j["stay"]["test"].contains("pan_error_deg"));
  ASSERT_TRUE(service->report().has_value());
  // Stay never moves: its error is the mean |tilt|, |pan| of the initial states, which an
  // evaluation of 10 fixed episodes reproduces.
  EXPECT_GT(service->report()->stay.train->tilt_error_deg + service->report()->stay.train->pan_error_deg, 0);

  // best.ckpt is the best train-split evaluation: its step is the recorded best update.
  auto best = checkpoint::LoadCheckpointFile((fs::path(dir_) / "best.ckpt").string());
  ASSERT_TRUE(best.ok());
  EXPECT_EQ(best->learner_step, service->best_update());
  EXPECT_EQ(best->extra.at("best_update"), std::to_string(service->best_update()));
}

// Evaluations between intervals (25, 50) and at a last update that ends none (55) get a row
// of their own, with the means since the previous row: still one row, and one value per
// TensorBoard tag, per update.
// Persons 03 and 04, whose faces show the pose mirrored (the face of tilt index t, pan
// index p is the train persons' face of 6 - t, 12 - p): an agent that acts on what it
// sees moves differently on them, so the validation and train figures differ.
std::shared_ptr<const env::EnvData> ValData() {
  auto d = std::make_shared<env::EnvData>(*env::testing::MakeTestEnvData(4));
  d->subjects.erase(d->subjects.begin(), d->subjects.begin() + 2);
  d->persons = {3, 4};
  for (env::EnvSubject& s : d->subjects) {
    std::reverse(s.faces.begin(), s.faces.end());  // index t * 13 + p becomes (6 - t) * 13 + (12 - p)
  }
  return d;
}

// The column `name` of metrics.csv's evaluation rows, with their updates.
std::vector<std::pair<std::int64_t, double>> EvalColumn(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!l.empty() && l.back() == ',') cells.push_back("");
    return cells;
  };
  const std::vector<std::string> header = split(line);
  const auto at = std::find(header.begin(), header.end(), name) - header.begin();
  std::vector<std::pair<std::int64_t, double>> out;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    if (at < static_cast<long>(cells.size()) && !cells[at].empty()) {
      out.push_back({std::stoll(cells[0]), std::stod(cells[at])});
    }
  }
  return out;
}

TEST_F(LearnerServiceTest, AValidationSplitSelectsBestCheckpointAndIsReported) {
  auto service = MakeService(kConfig, nullptr, ValData());
  ASSERT_NE(service, nullptr);
  LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 5);
  RecordingLink link;
  auto outcome = service->Run(&source, &link);
  ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
  ASSERT_TRUE(service->report().has_value());
  const EvalReport& report = *service->report();
  ASSERT_TRUE(report.learned.val.has_value());
  ASSERT_TRUE(report.learned.train.has_value());

  // best.ckpt re-evaluated on the validation persons scores what selection saw; on the
  // train persons it scores something else, which selection on train would have kept.
  EXPECT_NEAR(EvalScore(*report.learned.val), service->best_score(), 1e-9);
  EXPECT_GT(std::abs(EvalScore(*report.learned.train) - service->best_score()), 1e-6);

  // metrics.csv: eval_* on the validation persons pick the best update; train_eval_* beside.
  const std::string metrics = (fs::path(dir_) / "metrics.csv").string();
  const auto val = EvalColumn(metrics, "eval_score");
  const auto train = EvalColumn(metrics, "train_eval_score");
  ASSERT_EQ(val.size(), 3u);  // updates 20, 40, 60
  ASSERT_EQ(train.size(), 3u);
  const auto best = std::min_element(val.begin(), val.end(),
                                     [](const auto& x, const auto& y) { return x.second < y.second; });
  EXPECT_EQ(best->first, service->best_update());
  bool differ = false;
  for (std::size_t i = 0; i < val.size(); ++i) differ |= std::abs(val[i].second - train[i].second) > 1e-3;
  EXPECT_TRUE(differ);
  ExpectEventsMatchMetricsCsv();

  std::ifstream in(fs::path(dir_) / "eval.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["val_persons"], "03-04");
  for (const char* method : {"learned", "stay"}) {
    ASSERT_TRUE(j[method]["val"].is_object()) << method;
    EXPECT_TRUE(j[method]["val"]["per_person"].contains("03")) << method;
    EXPECT_TRUE(j[method]["val"]["per_person"].contains("04")) << method;
    EXPECT_FALSE(j[method]["val"]["per_person"].contains("01")) << method;
    EXPECT_TRUE(j[method]["train"]["per_person"].contains("01")) << method;
    EXPECT_EQ(j[method]["train"]["per_region"].size(), 4u) << method;
  }
  std::ifstream md_in(fs::path(dir_) / "eval.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| Val tilt (deg) | Val pan (deg) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 04 | val |"), std::string::npos) << md;
  EXPECT_NE(md.find("| tilt>15 pan>45 | test |"), std::string::npos) << md;
}

TEST_F(LearnerServiceTest, WithoutAValidationSplitTheMetricsAndTableKeepTheirColumns) {
  auto service = MakeService(kConfig);
  ASSERT_NE(service, nullptr);
  LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 5);
  RecordingLink link;
  ASSERT_TRUE(service->Run(&source, &link).ok());
  std::ifstream in(fs::path(dir_) / "metrics.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, MetricsCsv::Header());
  EXPECT_FALSE(service->report()->learned.val.has_value());
  EXPECT_NEAR(EvalScore(*service->report()->learned.train), service->best_score(), 1e-9);
}

TEST_F(LearnerServiceTest, EvaluationsOffTheMetricsIntervalGetOneRowEach) {
  auto service = MakeService(
      "name: \"svc\" env { kind: \"dcs\" } "
      "learner { batch: 8 total_updates: 55 eval_every: 25 eval_episodes: 10 checkpoint_every: 100 }");
  ASSERT_NE(service, nullptr);
  LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 5);
  RecordingLink link;
  auto outcome = service->Run(&source, &link);
  ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
  EXPECT_EQ(MetricsUpdates(), (std::vector<std::int64_t>{10, 20, 25, 30, 40, 50, 55}));
  ExpectEventsMatchMetricsCsv();
  auto want = tb::ExpectedFromMetricsCsv((fs::path(dir_) / "metrics.csv").string());
  ASSERT_TRUE(want.ok());
  int evals = 0, zeros = 0;
  for (const tb::ExpectedScalar& w : *want) {
    evals += w.tag == "eval/score";
    zeros += std::strtod(w.text.c_str(), nullptr) == 0.0;
  }
  EXPECT_EQ(evals, 3);
  EXPECT_GE(zeros, 1);  // updates_per_s before the first second has passed, at least
}

TEST_F(LearnerServiceTest, InterruptSavesACheckpointAndARestartResumesFromIt) {
  std::atomic<bool> interrupted{false};
  {
    auto service = MakeService(kConfig, &interrupted);
    ASSERT_NE(service, nullptr);
    LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 5);
    source.InterruptAfter(33, &interrupted);
    RecordingLink link;
    auto outcome = service->Run(&source, &link);
    ASSERT_TRUE(outcome.ok()) << outcome.status().ToString();
    EXPECT_EQ(*outcome, RunOutcome::kStopped);
    EXPECT_EQ(service->core().step(), 33);
    EXPECT_FALSE(link.stop);  // a stopped learner does not stop the experiment
    EXPECT_TRUE(fs::exists(fs::path(dir_) / "ckpt-33.pb"));
    EXPECT_FALSE(fs::exists(fs::path(dir_) / "eval.md"));
  }
  const Life life = RunNextLife();
  ASSERT_TRUE(life.ok);
  EXPECT_EQ(life.outcome, RunOutcome::kFinished);
  EXPECT_EQ(life.step, 60);
  EXPECT_EQ(life.served, 60 - 33);  // continued from update 33, not from 0
  // The first version after a restart exceeds anything the first life could have sent.
  ASSERT_FALSE(life.versions.empty());
  EXPECT_GT(life.versions.front(), 34u);
  EXPECT_TRUE(fs::exists(fs::path(dir_) / "eval.json"));
  // The second life goes on from 33: no update gets a second row.
  EXPECT_EQ(MetricsUpdates(), (std::vector<std::int64_t>{10, 20, 30, 40, 50, 60}));
  ExpectEventsMatchMetricsCsv();
}

// A learner that dies after its last checkpoint (here: at 25, having written rows up to 30)
// writes the steps after that checkpoint again. metrics.csv keeps both lives' rows; the
// new life's SessionLog START at 26 makes TensorBoard drop the first life's values from 26
// on, so each tag still has one value per step.
TEST_F(LearnerServiceTest, ARestartedLearnerTellsTensorBoardToDropTheOrphanedSteps) {
  RunFirstLifeInterruptedAfter(33);
  ASSERT_TRUE(fs::remove(fs::path(dir_) / "ckpt-33.pb"));  // as if it died before saving it
  ASSERT_TRUE(fs::exists(fs::path(dir_) / "ckpt-25.pb"));
  const Life life = RunNextLife();
  ASSERT_TRUE(life.ok);
  EXPECT_EQ(life.served, 60 - 25);
  EXPECT_EQ(MetricsUpdates(), (std::vector<std::int64_t>{10, 20, 30, 30, 40, 50, 60}));
  ExpectEventsMatchMetricsCsv();
  // On the wire: a START per life, the second at 26.
  std::vector<std::int64_t> starts;
  for (const auto& f : fs::directory_iterator(dir_)) {
    if (f.path().filename().string().rfind("events.out.tfevents.", 0) != 0) continue;
    std::ifstream in(f.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto records = tb::ParseRecords(bytes);
    ASSERT_TRUE(records.ok()) << records.status().ToString();
    for (const std::string& r : *records) {
      auto e = tb::DecodeEventWire(r);
      ASSERT_TRUE(e.ok()) << e.status().ToString();
      if (e->session_start) starts.push_back(e->step);
    }
  }
  std::sort(starts.begin(), starts.end());
  EXPECT_EQ(starts, (std::vector<std::int64_t>{1, 26}));
}

// A checkpoint whose bookkeeping numbers are NaN, huge or negative (a hostile or corrupt
// file that still passes the checksum) resumes with the defaults instead of undefined casts.
TEST_F(LearnerServiceTest, NonFiniteOrHugeBookkeepingInACheckpointFallsBackToDefaults) {
  RunFirstLifeInterruptedAfter(20);
  const std::string ckpt = (fs::path(dir_) / "ckpt-20.pb").string();
  auto state = checkpoint::LoadCheckpointFile(ckpt);
  ASSERT_TRUE(state.ok()) << state.status().ToString();
  state->extra["best_update"] = "nan";
  state->extra["last_eval_update"] = "1e300";
  state->extra["weights_version"] = "-5";
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(ckpt, *state).ok());
  const Life life = RunNextLife();
  ASSERT_TRUE(life.ok);
  EXPECT_EQ(life.outcome, RunOutcome::kFinished);
  EXPECT_EQ(life.step, 60);
  ASSERT_FALSE(life.versions.empty());
  // Not a wrapped-around negative version: the second life's base (2^32) and a little.
  EXPECT_LT(life.versions.front(), (1ull << 32) + 1000u);
}

// A learner that dies before its first checkpoint starts over at update 0, and its versions
// still exceed everything its earlier life published: actors keep only newer versions.
TEST_F(LearnerServiceTest, ARestartWithoutACheckpointStillPublishesNewerVersions) {
  const std::vector<std::uint64_t> first_life = RunFirstLifeInterruptedAfter(20);
  ASSERT_FALSE(first_life.empty());
  const std::uint64_t last_of_first_life = first_life.back();
  for (const auto& f : fs::directory_iterator(dir_)) {  // as if it died before saving any
    if (f.path().filename().string().rfind("ckpt-", 0) == 0) fs::remove(f.path());
  }
  const Life life = RunNextLife();
  ASSERT_TRUE(life.ok);
  EXPECT_EQ(life.served, 60);  // started over
  ASSERT_FALSE(life.versions.empty());
  EXPECT_GT(life.versions.front(), last_of_first_life);
  std::ifstream lives(fs::path(dir_) / "learner.lives");
  std::string count;
  std::getline(lives, count);
  EXPECT_EQ(count, "2");
}

TEST_F(LearnerServiceTest, ControlStopEndsTheLoopWithoutTheFinalTable) {
  auto service = MakeService(kConfig);
  ASSERT_NE(service, nullptr);
  LocalReplaySource source(env::EnvKind::kDcs, env::testing::MakeTestEnvData(2), 8, 5);
  RecordingLink link;
  link.stop = true;  // someone else asked the experiment to stop
  auto outcome = service->Run(&source, &link);
  ASSERT_TRUE(outcome.ok());
  EXPECT_EQ(*outcome, RunOutcome::kStopped);
  EXPECT_EQ(source.served(), 0);
  EXPECT_EQ(link.versions.size(), 1u);  // the initial weights still went out
  EXPECT_FALSE(fs::exists(fs::path(dir_) / "eval.md"));
}

}  // namespace
}  // namespace camrl::learner
