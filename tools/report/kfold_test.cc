#include "tools/report/kfold.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "common/config/config.h"

namespace camrl::report {
namespace {

using Folds = std::vector<std::vector<int>>;

TEST(PersonFolds, CutsTheSortedPersonsIntoContiguousBlocks) {
  EXPECT_EQ(PersonFolds({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 5).value(),
            (Folds{{1, 2}, {3, 4}, {5, 6}, {7, 8}, {9, 10}}));
  EXPECT_EQ(PersonFolds({10, 9, 8, 7, 6, 5, 4, 3, 2, 1}, 3).value(), (Folds{{1, 2, 3, 4}, {5, 6, 7}, {8, 9, 10}}));
  EXPECT_EQ(PersonFolds({2, 5, 7}, 3).value(), (Folds{{2}, {5}, {7}}));
}

TEST(PersonFolds, RefusesFoldCountsThatLeaveAFoldEmptyOrNothingToTrainOn) {
  for (int k : {0, 1, 4}) {
    auto f = PersonFolds({1, 2, 3}, k);
    ASSERT_FALSE(f.ok()) << k;
    EXPECT_NE(f.status().message().find("must be 2..3"), std::string::npos) << f.status().message();
  }
}

ExperimentConfig Config(const std::string& data) {
  auto c = config::ParseConfig("name: \"k\"\ndata { synthetic: true " + data + " }\n", "k.pbtxt");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? *c : ExperimentConfig();
}

TEST(FoldExperiments, HoldsEachFoldOutAsTheValidationPersonsOncePerSeed) {
  auto runs = FoldExperiments(Config(""), "k.pbtxt", 5, 2);
  ASSERT_TRUE(runs.ok()) << runs.status().ToString();
  ASSERT_EQ(runs->size(), 10u);
  const FoldRun& first = (*runs)[0];
  EXPECT_EQ(first.experiment.id, "k-fold1-s1");
  EXPECT_EQ(first.experiment.config.name(), "k-fold1-s1");
  EXPECT_EQ(config::ValPersons(first.experiment.config), (std::vector<int>{1, 2}));
  EXPECT_EQ(config::TrainPersons(first.experiment.config), (std::vector<int>{3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(config::TestPersons(first.experiment.config), (std::vector<int>{11, 12, 13, 14, 15}));
  const FoldRun& last = (*runs)[9];
  EXPECT_EQ(last.experiment.id, "k-fold5-s2");
  EXPECT_EQ(last.fold, 5);
  EXPECT_EQ(last.seed, 2);
  EXPECT_EQ(config::ValPersons(last.experiment.config), (std::vector<int>{9, 10}));
  EXPECT_EQ(config::TrainPersons(last.experiment.config), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
  // Seed 2 changes the seeds, seed 1 keeps the config's.
  EXPECT_EQ(first.experiment.config.learner().seed(), Config("").learner().seed());
  EXPECT_EQ(last.experiment.config.learner().seed(), 2u);
}

TEST(FoldExperiments, FoldsTheConfigsOwnTrainPersons) {
  auto runs = FoldExperiments(Config("train_persons: [2, 4, 6, 8]"), "k.pbtxt", 2, 1);
  ASSERT_TRUE(runs.ok()) << runs.status().ToString();
  ASSERT_EQ(runs->size(), 2u);
  EXPECT_EQ(config::ValPersons((*runs)[1].experiment.config), (std::vector<int>{6, 8}));
  EXPECT_EQ(config::TrainPersons((*runs)[1].experiment.config), (std::vector<int>{2, 4}));
}

TEST(FoldExperiments, RefusesAConfigThatAlreadyHoldsPersonsOut) {
  auto runs = FoldExperiments(Config("val_persons: [3]"), "k.pbtxt", 3, 1);
  ASSERT_FALSE(runs.ok());
  EXPECT_NE(runs.status().message().find("data.val_persons is set in k.pbtxt"), std::string::npos);
}

TEST(Spread, MeanSampleStdMinMax) {
  const Spread s = SpreadOf({1, 2, 3, 6});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(14.0 / 3));
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 6);
  EXPECT_EQ(SpreadOf({4}).std, 0);
  EXPECT_EQ(SpreadOf({}).n, 0);
}

TEST(KfoldTable, RowsPerRunAndTheSpreadOverTheFinishedOnes) {
  auto runs = FoldExperiments(Config("train_persons: [1, 2, 3]"), "k.pbtxt", 3, 1).value();
  std::vector<Result> results(3);
  for (int i : {0, 1}) {
    results[i].finished = true;
    results[i].val = {true, {1.0 + i, 10.0 + 2 * i}};
    results[i].train = {true, {0.5, 0.25}};
    results[i].best_update = 100;
  }
  const std::string md = KfoldMarkdown(runs, results, "tilt", "pan", "");
  EXPECT_NE(md.find("| k-fold1-s1 | 1 | 1 | 01 | 1.00 / 10.00 | 0.50 / 0.25 | n/a | 100 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| k-fold3-s1 | 3 | 1 | 03 | not run yet |"), std::string::npos) << md;
  EXPECT_NE(md.find("n = 2 of 3"), std::string::npos) << md;
  EXPECT_NE(md.find("| Val tilt | 1.50 | 0.71 | 1.00 | 2.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Val pan | 11.00 | 1.41 | 10.00 | 12.00 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| Test tilt |"), std::string::npos) << md;  // no summary row without test figures
  const nlohmann::json j = nlohmann::json::parse(KfoldJson(runs, results));
  EXPECT_EQ(j["runs"].size(), 3u);
  EXPECT_EQ(j["runs"][1]["val"][1], 12.0);
  EXPECT_TRUE(j["runs"][2]["val"].is_null());
  EXPECT_EQ(j["summary"]["val_a"]["n"], 2);
  EXPECT_DOUBLE_EQ(j["summary"]["val_a"]["mean"].get<double>(), 1.5);
  EXPECT_EQ(j["summary"]["test_a"]["n"], 0);
}

}  // namespace
}  // namespace camrl::report
