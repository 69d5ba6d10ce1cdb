// `camrl kfold` end to end on the 4-person synthetic set: 2 folds of the train persons
// 01-03, one tiny run each through the real system (replay + learner + actor processes,
// DDS domains 228-229), the table, and a second invocation that runs nothing again.
#include <gtest/gtest.h>

#include <string>

#include "tools/report/command_test_fixture.h"

namespace {

using camrl::report_test::Shell;
using camrl::report_test::Slurp;
namespace fs = std::filesystem;

class KfoldRunTest : public camrl::report_test::CommandTest {
 protected:
  KfoldRunTest() : CommandTest("camrl_kfold_test_") {}
  std::string Kfold(const std::string& extra) {
    return std::string(CAMRL_TEST_BIN) + " kfold --config " + src_ + "/tests/configs/tiny_synth.pbtxt --runs " +
           (dir_ / "runs").string() + " --out " + (dir_ / "out" / "kfold.md").string() + " " + extra;
  }
};

TEST_F(KfoldRunTest, RunsOneTrainingPerFoldWritesTheTableAndResumes) {
  std::string out;
  ASSERT_EQ(Shell(Kfold("--folds 2 --max-updates 20 --domain-base 228 --threads 1"), &out), 0) << out;
  EXPECT_NE(out.find("fold 1: val persons 01-02"), std::string::npos) << out;
  EXPECT_NE(out.find("fold 2: val persons 03"), std::string::npos) << out;
  EXPECT_NE(out.find("finished tiny-fold1-s1"), std::string::npos) << out;
  EXPECT_NE(out.find("finished tiny-fold2-s1"), std::string::npos) << out;
  const std::string md = Slurp(dir_ / "out" / "kfold.md");
  EXPECT_NE(md.find("| tiny-fold1-s1 | 1 | 1 | 01-02 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| tiny-fold2-s1 | 2 | 1 | 03 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("not run yet"), std::string::npos) << md;
  EXPECT_NE(md.find("n = 2 of 2"), std::string::npos) << md;
  EXPECT_NE(md.find("| Val tilt |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Test pan |"), std::string::npos) << md;  // person 04 is in the set
  EXPECT_TRUE(fs::exists(dir_ / "out" / "kfold.json"));

  // Each run held its fold out: the learner selected on it, the actor never loaded it.
  const std::string eval = Slurp(dir_ / "runs" / "tiny-fold2-s1" / "eval.json");
  EXPECT_NE(eval.find("\"val_persons\": \"03\""), std::string::npos) << eval;
  EXPECT_NE(eval.find("\"train_persons\": \"01-02\""), std::string::npos) << eval;
  const std::string metrics = Slurp(dir_ / "runs" / "tiny-fold2-s1" / "metrics.csv");
  EXPECT_NE(metrics.find("train_eval_score"), std::string::npos) << metrics;
  std::string actor_log;
  for (const auto& f : fs::directory_iterator(dir_ / "runs" / "tiny-fold2-s1" / "logs")) {
    if (f.path().filename().string().rfind("actor", 0) == 0) actor_log += Slurp(f.path());
  }
  EXPECT_NE(actor_log.find("on persons 01-02 "), std::string::npos) << actor_log;

  ASSERT_EQ(Shell(Kfold("--folds 2 --max-updates 20 --domain-base 228 --threads 1"), &out), 0) << out;
  EXPECT_NE(out.find("tiny-fold1-s1 finished earlier"), std::string::npos) << out;
  EXPECT_NE(out.find("0 experiments to run"), std::string::npos) << out;
}

TEST_F(KfoldRunTest, ClearErrorsForBadFoldCounts) {
  std::string out;
  EXPECT_NE(Shell(Kfold("--folds 4"), &out), 0);
  EXPECT_NE(out.find("--folds 4: must be 2..3 for the 3 train persons 01-03"), std::string::npos) << out;
  EXPECT_NE(Shell(Kfold("--folds 2 --data /nonexistent/hpid"), &out), 0);
  EXPECT_NE(out.find("/nonexistent/hpid: no such directory"), std::string::npos) << out;
}

}  // namespace
