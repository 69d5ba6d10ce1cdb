// `camrl reproduce` end to end on a small synthetic set: one experiment through the real
// system (replay + learner + actor processes, budget capped), the baselines, the table, and
// a second invocation that skips what finished. The paper's budgets are scripts, not tests.
#include <gtest/gtest.h>

#include <string>

#include "tools/report/command_test_fixture.h"

namespace {

using camrl::report_test::Shell;
using camrl::report_test::Slurp;
namespace fs = std::filesystem;

class ReproduceTest : public camrl::report_test::CommandTest {
 protected:
  ReproduceTest() : CommandTest("camrl_reproduce_test_") {}
  // --report-only runs nothing, so it takes none of the options that shape running.
  std::string Reproduce(const std::string& extra) {
    const std::string running = extra == "--report-only" ? "" : " --domain-base 196 --jobs 1";
    return std::string(CAMRL_TEST_BIN) + " reproduce table4 --only dcs-ddqn-hint-s1 --max-updates 200 --pose-epochs 1" +
           " --configs " + src_ + "/deploy/configs --data " + (dir_ / "data").string() + " --runs " +
           (dir_ / "runs").string() + " --out " + (dir_ / "results").string() + running + " " + extra;
  }
};

TEST_F(ReproduceTest, RunsThroughTheRealSystemWritesTheTableWithTestRowsAndResumes) {
  std::string out;
  ASSERT_EQ(Shell(std::string(CAMRL_TEST_BIN) + " dataset synth --out " + (dir_ / "data").string(), &out), 0) << out;
  ASSERT_EQ(Shell(Reproduce(""), &out), 0) << out;
  EXPECT_NE(out.find("finished dcs-ddqn-hint-s1"), std::string::npos) << out;
  const std::string md = Slurp(dir_ / "results" / "table4.md");
  ASSERT_FALSE(md.empty()) << out;
  // The paper's row beside a measured one, train and test (persons 11-15 are in the set).
  EXPECT_NE(md.find("| DDQN hint | 0.69 / 0.72 | "), std::string::npos) << md;
  EXPECT_EQ(md.find("| DDQN hint | 0.69 / 0.72 | not run yet"), std::string::npos) << md;
  EXPECT_EQ(md.find("absent from the data directory"), std::string::npos) << md;
  EXPECT_NE(md.find("| Stay | 29.94 / 48.24 | "), std::string::npos) << md;
  EXPECT_EQ(md.find("| Stay | 29.94 / 48.24 | not run yet"), std::string::npos) << md;
  EXPECT_NE(md.find("| Pose regression | 6.87 / 7.44 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| dcs-ddqn-hint-s1 | `dcs_hint.pbtxt` | yes | 1 |"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir_ / "results" / "figures" / "fig3_dcs_q_reward.png"));
  // A second invocation runs nothing again.
  ASSERT_EQ(Shell(Reproduce(""), &out), 0) << out;
  EXPECT_NE(out.find("dcs-ddqn-hint-s1 finished earlier"), std::string::npos) << out;
  EXPECT_NE(out.find("0 experiments to run"), std::string::npos) << out;
  // On a new machine (no run directories) the archived results in results/runs still count.
  EXPECT_TRUE(fs::exists(dir_ / "results" / "runs" / "dcs-ddqn-hint-s1" / "eval.json"));
  fs::remove_all(dir_ / "runs");
  ASSERT_EQ(Shell(Reproduce("--report-only"), &out), 0) << out;
  const std::string again = Slurp(dir_ / "results" / "table4.md");
  EXPECT_NE(again.find("| dcs-ddqn-hint-s1 | `dcs_hint.pbtxt` | yes | 1 |"), std::string::npos) << again;
  // --only selects what runs, not what the table shows: the finished hint run stays in it.
  std::string other = Reproduce("--report-only");
  other.replace(other.find("--only dcs-ddqn-hint-s1"), 23, "--only dcs-ddqn-plain-s1");
  ASSERT_EQ(Shell(other, &out), 0) << out;
  const std::string third = Slurp(dir_ / "results" / "table4.md");
  EXPECT_NE(third.find("| dcs-ddqn-hint-s1 | `dcs_hint.pbtxt` | yes | 1 |"), std::string::npos) << third;
}

TEST_F(ReproduceTest, ClearErrorsForMissingDataAndUnknownTargets) {
  std::string out;
  EXPECT_NE(Shell(std::string(CAMRL_TEST_BIN) + " reproduce table2 --configs " + src_ +
                      "/deploy/configs --data /nonexistent/hpid",
                  &out),
            0);
  EXPECT_NE(out.find("/nonexistent/hpid: no such directory"), std::string::npos) << out;
  EXPECT_NE(Shell(std::string(CAMRL_TEST_BIN) + " reproduce table9 --data /tmp", &out), 0);
  EXPECT_EQ(Shell(std::string(CAMRL_TEST_BIN) + " reproduce all --list --configs " + src_ + "/deploy/configs", &out), 0);
  EXPECT_NE(out.find("experiments"), std::string::npos) << out;
}

}  // namespace
