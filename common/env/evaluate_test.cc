#include "common/env/evaluate.h"

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "common/data/dataset.h"
#include "common/data/synth.h"
#include "common/env/test_env_data.h"

namespace camrl::env {
namespace {
namespace fs = std::filesystem;

std::string RealHpidDir() {
  const char* src = std::getenv("CAMRL_SOURCE_DIR");
  std::string dir = std::string(src ? src : ".") + "/../shared/hpid";
  return fs::is_directory(dir + "/Person01") ? dir : "";
}

std::shared_ptr<const EnvData> RealTrainData() {
  static std::shared_ptr<const EnvData> cached = [] () -> std::shared_ptr<const EnvData> {
    std::string root = RealHpidDir();
    if (root.empty()) return nullptr;
    data::LoadOptions opt;
    opt.scenes = data::ScenePoses::kCcs;
    auto ds = data::LoadHpid(root, data::DefaultTrainPersons(), opt);
    CAMRL_CHECK(ds.ok());
    return PrepareEnvData(*ds).value();
  }();
  return cached;
}

// Two synthetic persons written to disk and read back through the loader, once per process.
std::shared_ptr<const EnvData> SyntheticData() {
  static std::shared_ptr<const EnvData> cached = [] {
    fs::path dir = fs::temp_directory_path() / ("camrl_eval_synth_" + std::to_string(::getpid()));
    data::SynthOptions opt;
    opt.persons = 2;
    CAMRL_CHECK(data::WriteSyntheticHpid(dir.string(), opt).ok());
    data::LoadOptions lo;
    lo.scenes = data::ScenePoses::kCcs;
    auto ds = data::LoadHpid(dir.string(), data::DefaultTrainPersons(), lo);
    CAMRL_CHECK(ds.ok());
    fs::remove_all(dir);
    return PrepareEnvData(*ds).value();
  }();
  return cached;
}

void ExpectPaperStayAndOracleFigures(std::shared_ptr<const EnvData> data) {
  auto stay = MakeStayAgent();
  auto oracle = MakeOracleAgent();
  auto dcs = Evaluate(EnvKind::kDcs, data, *stay).value();
  EXPECT_NEAR(dcs.tilt_error_deg, 30.0, 1.5);
  EXPECT_NEAR(dcs.pan_error_deg, 48.5, 2.5);
  auto ccs = Evaluate(EnvKind::kCcs, data, *stay).value();
  EXPECT_NEAR(ccs.zoom_error_px, 40.0, 2.5);
  auto best = Evaluate(EnvKind::kDcs, data, *oracle).value();
  for (const EnvState& s : best.final_states) ASSERT_TRUE(s.tilt == 0 && s.pan == 0);
  for (EnvKind k : {EnvKind::kCcs, EnvKind::kCcsCont}) {
    auto r = Evaluate(k, data, *oracle).value();
    EXPECT_LE(r.position_error_px, 10.0) << EnvKindName(k);
    EXPECT_LE(r.zoom_error_px, 5.0) << EnvKindName(k);
  }
}

TEST(Evaluate, StayAndOracleFiguresOnSyntheticPersons) {
  ExpectPaperStayAndOracleFigures(SyntheticData());
}

TEST(Evaluate, StayOnDcsMatchesTheAnalyticMeans) {
  auto data = testing::MakeTestEnvData(4);
  auto stay = MakeStayAgent();
  auto r = Evaluate(EnvKind::kDcs, data, *stay).value();
  EXPECT_EQ(r.episodes, 500);
  EXPECT_NEAR(r.tilt_error_deg, 30.0, 1.5);
  EXPECT_NEAR(r.pan_error_deg, 48.5, 2.5);
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ(r.final_states[i].tilt, r.initial_states[i].tilt);
    EXPECT_EQ(r.final_states[i].pan, r.initial_states[i].pan);
  }
}

TEST(Evaluate, EveryAgentMeetsTheSameInitialStatesWhateverTheBatch) {
  auto data = testing::MakeTestEnvData(4);
  auto stay = MakeStayAgent();
  auto oracle = MakeOracleAgent();
  EvalOptions small;
  small.batch = 7;
  small.env.episode_length = 3;  // only the initial states matter here
  EvalOptions full;
  full.env.episode_length = 3;
  auto a = Evaluate(EnvKind::kCcs, data, *stay, full).value();
  auto b = Evaluate(EnvKind::kCcs, data, *oracle, small).value();
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ(a.initial_states[i].cx, b.initial_states[i].cx);
    EXPECT_EQ(a.initial_states[i].z, b.initial_states[i].z);
    EXPECT_EQ(a.initial_states[i].fx, b.initial_states[i].fx);
  }
  EvalOptions other = full;
  other.seed = 1;
  auto c = Evaluate(EnvKind::kCcs, data, *stay, other).value();
  EXPECT_NE(a.initial_states[0].cx + 1000 * a.initial_states[1].cx,
            c.initial_states[0].cx + 1000 * c.initial_states[1].cx);
}

TEST(Evaluate, OracleEndsFrontalInEveryDcsEpisode) {
  auto oracle = MakeOracleAgent();
  auto r = Evaluate(EnvKind::kDcs, testing::MakeTestEnvData(3), *oracle).value();
  for (const EnvState& s : r.final_states) {
    ASSERT_EQ(s.tilt, 0);
    ASSERT_EQ(s.pan, 0);
  }
  EXPECT_EQ(r.tilt_error_deg, 0.0);
}

TEST(Evaluate, OracleReachesTheFaceOnBothCcsKinds) {
  auto oracle = MakeOracleAgent();
  for (EnvKind k : {EnvKind::kCcs, EnvKind::kCcsCont}) {
    auto r = Evaluate(k, testing::MakeTestEnvData(3), *oracle).value();
    EXPECT_LE(r.position_error_px, 10.0) << EnvKindName(k);
    EXPECT_LE(r.zoom_error_px, 5.0) << EnvKindName(k);
  }
}

TEST(Evaluate, StayAndOracleFiguresOnRealPersons01To10) {
  auto data = RealTrainData();
  if (!data) GTEST_SKIP() << "real HPID not found at $CAMRL_SOURCE_DIR/../shared/hpid";
  ExpectPaperStayAndOracleFigures(data);
}

TEST(Evaluate, RejectsBadOptionsAndPassesOnAgentFailures) {
  struct Failing : Agent {
    std::string name() const override { return "failing"; }
    Status Act(const AgentInput&, Action*) override { return InternalError("net broke"); }
  } failing;
  auto data = testing::MakeTestEnvData(1);
  auto r = Evaluate(EnvKind::kDcs, data, failing);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("net broke"), std::string::npos);
  EvalOptions bad;
  bad.episodes = 0;
  EXPECT_FALSE(Evaluate(EnvKind::kDcs, data, *MakeStayAgent(), bad).ok());
}

TEST(Evaluate, JsonHasThePapersKeysPerKind) {
  auto data = testing::MakeTestEnvData(1);
  EvalOptions few;
  few.episodes = 10;
  auto dcs = Evaluate(EnvKind::kDcs, data, *MakeStayAgent(), few).value();
  std::string j = EvalResultJson(dcs, "train", "stay");
  EXPECT_NE(j.find("\"env\":\"dcs\""), std::string::npos);
  EXPECT_NE(j.find("\"tilt_error_deg\""), std::string::npos);
  EXPECT_NE(j.find("\"episodes\":10"), std::string::npos);
  auto ccs = Evaluate(EnvKind::kCcsCont, data, *MakeStayAgent(), few).value();
  j = EvalResultJson(ccs, "test", "stay");
  EXPECT_NE(j.find("\"position_error_px\""), std::string::npos);
  EXPECT_EQ(j.find("tilt_error_deg"), std::string::npos);
}

TEST(Evaluate, BreaksTheFiguresDownPerPersonAndInitialPoseRegion) {
  auto data = testing::MakeTestEnvData(3);  // persons 1, 2, 3
  auto r = Evaluate(EnvKind::kDcs, data, *MakeStayAgent()).value();
  ASSERT_EQ(r.per_person.size(), 3u);
  int episodes = 0;
  double tilt = 0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.per_person[i].key, std::string("0") + std::to_string(i + 1));
    EXPECT_GT(r.per_person[i].episodes, 100);  // about 500 / 3 each
    episodes += r.per_person[i].episodes;
    tilt += r.per_person[i].tilt_error_deg * r.per_person[i].episodes;
  }
  EXPECT_EQ(episodes, 500);
  EXPECT_NEAR(tilt / 500, r.tilt_error_deg, 1e-9);
  // Stay ends where it starts, so each region's errors lie inside its bands.
  ASSERT_EQ(r.per_region.size(), 4u);
  EXPECT_EQ(r.per_region[0].key, "tilt<=15 pan<=45");
  EXPECT_LE(r.per_region[0].tilt_error_deg, 15.0);
  EXPECT_LE(r.per_region[0].pan_error_deg, 45.0);
  EXPECT_EQ(r.per_region[3].key, "tilt>15 pan>45");
  EXPECT_GE(r.per_region[3].tilt_error_deg, 30.0);
  EXPECT_GE(r.per_region[3].pan_error_deg, 60.0);
  int region_episodes = 0;
  for (const EvalGroup& g : r.per_region) region_episodes += g.episodes;
  EXPECT_EQ(region_episodes, 500);
  // The oracle reaches frontal from everywhere: zero in every group.
  auto best = Evaluate(EnvKind::kDcs, data, *MakeOracleAgent()).value();
  for (const EvalGroup& g : best.per_person) EXPECT_EQ(g.tilt_error_deg + g.pan_error_deg, 0.0) << g.key;
  const std::string j = EvalResultJson(r, "train", "stay");
  EXPECT_NE(j.find("\"per_person\":{\"01\":{\"episodes\":"), std::string::npos) << j;
  EXPECT_NE(j.find("\"per_region\":{\"tilt<=15 pan<=45\":{"), std::string::npos) << j;
  const std::string table = EvalResultTable(r, "train", "stay");
  EXPECT_NE(table.find("tilt>15 pan>45"), std::string::npos) << table;
}

TEST(Evaluate, CcsRegionsUseItsNarrowerPanGrid) {
  EXPECT_EQ(InitialPoseRegion(EnvKind::kCcs, -15, 15), "tilt<=15 pan<=15");
  EXPECT_EQ(InitialPoseRegion(EnvKind::kCcs, 30, -30), "tilt>15 pan>15");
  EXPECT_EQ(InitialPoseRegion(EnvKind::kDcs, 0, -45), "tilt<=15 pan<=45");
  EXPECT_EQ(InitialPoseRegion(EnvKind::kDcs, -60, 60), "tilt>15 pan>45");
}

TEST(AgentRegistry, CreatesBuiltinsAndNamesTheKnownOnesOnAMiss) {
  AgentRegistry reg;
  AddBuiltinAgents(&reg);
  EXPECT_TRUE(reg.Create("stay", {}).ok());
  EXPECT_TRUE(reg.Create("oracle", {}).ok());
  auto miss = reg.Create("dqn", {});
  ASSERT_FALSE(miss.ok());
  EXPECT_NE(miss.status().message().find("oracle, stay"), std::string::npos);
}

}  // namespace
}  // namespace camrl::env
