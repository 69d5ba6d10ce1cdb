#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "common/config/config.h"
#include "tools/report/catalog.h"
#include "tools/report/figures.h"
#include "tools/report/report.h"
#include "tools/report/runner.h"

namespace camrl::report {
namespace {

namespace fs = std::filesystem;

CatalogOptions Options() {
  CatalogOptions o;
  const char* src = std::getenv("CAMRL_SOURCE_DIR");
  o.configs_dir = std::string(src != nullptr ? src : ".") + "/deploy/configs";
  return o;
}

const Row& FindRow(const Table& t, const std::string& label) {
  for (const Row& r : t.rows) {
    if (r.label == label) return r;
  }
  ADD_FAILURE() << "no row " << label;
  return t.rows.front();
}

TEST(CatalogTest, EveryTargetBuildsWithUniqueIdsAndOneDefinitionPerSharedId) {
  auto all = Catalog("all", Options());
  ASSERT_TRUE(all.ok()) << all.status().message();
  ASSERT_EQ(all->size(), 5u);
  std::map<std::string, std::string> config_of;  // id -> config text
  for (const Table& t : *all) {
    for (const Row& r : t.rows) {
      for (const Experiment& e : r.runs) {
        const std::string text = config::ToText(e.config);
        auto [it, inserted] = config_of.emplace(e.id, text);
        // An id shared by two tables (Table 6's batch norm = Table 4's hint) is the same run.
        EXPECT_EQ(it->second, text) << e.id;
        EXPECT_EQ(e.config.name(), e.id);
      }
    }
  }
  EXPECT_EQ(Catalog("table7", Options()).status().code(), StatusCode::kInvalidArgument);
}

TEST(CatalogTest, FaithfulRowsAreTheDeployConfigsUnchanged) {
  auto t4 = Catalog("table4", Options());
  ASSERT_TRUE(t4.ok()) << t4.status().message();
  const Row& hint = FindRow(t4->front(), "DDQN hint");
  ASSERT_EQ(hint.runs.size(), 3u);
  auto base = config::LoadConfigUnvalidated(Options().configs_dir + "/dcs_hint.pbtxt");
  ASSERT_TRUE(base.ok());
  ExperimentConfig expect = *base;
  expect.set_name(hint.runs[0].id);
  EXPECT_EQ(config::ToText(hint.runs[0].config), config::ToText(expect));
  // Seeds 2 and 3 differ from seed 1 in the seeds only.
  ExperimentConfig s2 = hint.runs[1].config;
  EXPECT_EQ(s2.learner().seed(), 2u);
  EXPECT_EQ(s2.actor().seed(), 2u);
  s2.mutable_learner()->set_seed(1);
  s2.mutable_actor()->set_seed(1);
  s2.mutable_replay()->clear_seed();
  s2.set_name(hint.runs[0].id);
  EXPECT_EQ(config::ToText(s2), config::ToText(expect));
  // Improvement rows are extra rows, marked as such.
  int improvements = 0;
  for (const Row& r : t4->front().rows) improvements += r.improvement;
  EXPECT_GE(improvements, 1);
}

// The authors'-code DDPG row runs each seed again (--ddpg-code-runs): the same configs under
// new ids after the first round, so the first round and the figures' run keep their names.
TEST(CatalogTest, AuthorsCodeDdpgRowRunsEachSeedAgain) {
  auto t5 = Catalog("table5", Options());
  ASSERT_TRUE(t5.ok()) << t5.status().message();
  const Row& code = FindRow(t5->front(), kDdpgAuthorsCodeRow);
  EXPECT_EQ(code.repeats, 3);
  ASSERT_EQ(code.runs.size(), 9u);
  EXPECT_EQ(code.runs[0].id, "ccs-ddpg-hint-code-s1");
  EXPECT_EQ(code.runs[2].id, "ccs-ddpg-hint-code-s3");
  EXPECT_EQ(code.runs[3].id, "ccs-ddpg-hint-code-s1-r2");
  EXPECT_EQ(code.runs[8].id, "ccs-ddpg-hint-code-s3-r3");
  for (int i = 3; i < 9; ++i) {  // the first round's configs, renamed
    ExperimentConfig again = code.runs[i].config;
    again.set_name(code.runs[i % 3].id);
    EXPECT_EQ(config::ToText(again), config::ToText(code.runs[i % 3].config)) << code.runs[i].id;
  }
  // The other rows, faithful or not, keep one run per seed.
  EXPECT_EQ(FindRow(t5->front(), "DDQN hint").runs.size(), 3u);
  EXPECT_EQ(FindRow(t5->front(), "DDPG hint").runs.size(), 3u);
  CatalogOptions once = Options();
  once.ddpg_code_repeats = 1;
  auto t5once = Catalog("table5", once);
  ASSERT_TRUE(t5once.ok());
  EXPECT_EQ(FindRow(t5once->front(), kDdpgAuthorsCodeRow).runs.size(), 3u);
}

// The lock-step rows are the authors'-code row's configs (seed for seed) with only what
// run.lockstep needs changed, and the second adds keras-rl's order and unclipped noise.
TEST(CatalogTest, LockStepRowsChangeTheAuthorsCodeRowOnlyInTheLoop) {
  auto t5 = Catalog("table5", Options());
  ASSERT_TRUE(t5.ok()) << t5.status().message();
  const Row& code = FindRow(t5->front(), kDdpgAuthorsCodeRow);
  const Row& lockstep = FindRow(t5->front(),
                                "DDPG hint, the authors' code in keras-rl's lock-step loop: one update per env step, "
                                "each action from the newest weights");
  const Row& keras = FindRow(t5->front(), "DDPG hint, the authors' code, keras-rl's order, unclipped noise and "
                                          "lock-step loop");
  ASSERT_EQ(lockstep.runs.size(), 3u);  // one run per seed: a lock-step run does not need a second
  ASSERT_EQ(keras.runs.size(), 3u);
  EXPECT_EQ(lockstep.runs[1].id, "ccs-ddpg-hint-lockstep-s2");
  EXPECT_EQ(keras.runs[2].id, "ccs-ddpg-hint-keras-lockstep-s3");
  for (int i = 0; i < 3; ++i) {
    ExperimentConfig expect = code.runs[i].config;
    expect.mutable_replay()->set_chunk_length(1);
    expect.mutable_replay()->set_error_buffer(32);
    expect.mutable_learner()->set_requests_in_flight(1);
    expect.mutable_actor()->set_act_before_weights(false);
    expect.mutable_run()->set_lockstep(true);
    expect.set_name(lockstep.runs[i].id);
    EXPECT_EQ(config::ToText(lockstep.runs[i].config), config::ToText(expect));
    expect.mutable_learner()->set_critic_steps_first(true);
    expect.mutable_actor()->set_clip_noisy_action(false);
    expect.set_name(keras.runs[i].id);
    EXPECT_EQ(config::ToText(keras.runs[i].config), config::ToText(expect));
  }
  EXPECT_FALSE(lockstep.improvement);
  EXPECT_FALSE(code.runs[0].config.run().lockstep());
}

// The Ape-X noise row is the authors'-code row with four actors and the per-actor noise,
// nothing else: the same updates, and so the same env steps over all actors.
TEST(CatalogTest, ApexNoiseRowChangesTheAuthorsCodeRowOnlyInItsActors) {
  auto t5 = Catalog("table5", Options());
  ASSERT_TRUE(t5.ok()) << t5.status().message();
  const Row& code = FindRow(t5->front(), kDdpgAuthorsCodeRow);
  const Row& apex = FindRow(t5->front(), "DDPG hint, the authors' code + Ape-X-style per-actor noise (4 actors, "
                                         "sigma 0.5 to 0.01)");
  EXPECT_TRUE(apex.improvement);
  ASSERT_EQ(apex.runs.size(), 3u);
  EXPECT_EQ(apex.runs[2].id, "ccs-ddpg-hint-code-apex-s3");
  for (int i = 0; i < 3; ++i) {
    ExperimentConfig expect = code.runs[i].config;
    expect.mutable_actor()->set_apex_noise(true);
    expect.mutable_actor()->set_apex_noise_max(0.5f);
    expect.mutable_run()->set_actors(4);
    expect.set_name(apex.runs[i].id);
    EXPECT_EQ(config::ToText(apex.runs[i].config), config::ToText(expect));
  }
  EXPECT_EQ(apex.runs[0].config.learner().total_updates(), 50000u);
  EXPECT_FLOAT_EQ(apex.runs[0].config.actor().noise_end(), 0.01f);
}

TEST(CatalogTest, ActorWarmupRowChangesTheAuthorsCodeRowOnlyInItsLearner) {
  auto t5 = Catalog("table5", Options());
  ASSERT_TRUE(t5.ok()) << t5.status().message();
  const Row& code = FindRow(t5->front(), kDdpgAuthorsCodeRow);
  const Row& warm = FindRow(t5->front(), "DDPG hint, the authors' code + critic-only first 5,000 updates (actor warm-up)");
  EXPECT_TRUE(warm.improvement);
  ASSERT_EQ(warm.runs.size(), 3u);
  EXPECT_EQ(warm.runs[1].id, "ccs-ddpg-hint-code-actorwarmup-s2");
  for (int i = 0; i < 3; ++i) {
    ExperimentConfig expect = code.runs[i].config;
    expect.mutable_learner()->set_actor_warmup_updates(5000);
    expect.set_name(warm.runs[i].id);
    EXPECT_EQ(config::ToText(warm.runs[i].config), config::ToText(expect));
  }
  EXPECT_EQ(warm.runs[0].config.learner().total_updates(), 50000u);
}

// The CCS-only combination of the two best DDQN changes: the augmentation config plus the
// moving average, with the hint rows' three seeds.
TEST(CatalogTest, AugmentationWithTheMovingAverageIsACcsRowOfThreeSeeds) {
  auto t5 = Catalog("table5", Options());
  ASSERT_TRUE(t5.ok()) << t5.status().message();
  const Row& combined = FindRow(t5->front(),
                                "DDQN hint + random-shift augmentation (DrQ), evaluating a 10,000-update "
                                "moving average");
  EXPECT_TRUE(combined.improvement);
  ASSERT_EQ(combined.runs.size(), 3u);
  EXPECT_EQ(combined.runs[2].id, "ccs-ddqn-hint-augment-ema-s3");
  EXPECT_EQ(combined.runs[0].config.learner().augment(), "shift");
  EXPECT_FLOAT_EQ(combined.runs[0].config.learner().eval_ema_tau(), 1e-4f);
  auto t4 = Catalog("table4", Options());
  ASSERT_TRUE(t4.ok());
  for (const Row& r : t4->front().rows) {  // not a Table 4 row: DCS is below a degree already
    EXPECT_EQ(r.label.find("augmentation (DrQ), evaluating"), std::string::npos) << r.label;
  }
}

TEST(CatalogTest, ShortRunsAndSweepValues) {
  auto t2 = Catalog("table2", Options());
  ASSERT_TRUE(t2.ok()) << t2.status().message();
  ASSERT_EQ(t2->front().rows.size(), 7u);
  const Row& r = FindRow(t2->front(), "e_thres = 0.2");
  EXPECT_FLOAT_EQ(r.runs[0].config.env().e_thres(), 0.2f);
  EXPECT_EQ(r.runs[0].config.env().reward(), "clipped");
  EXPECT_EQ(r.runs[0].config.learner().total_updates(), 4500u);
  EXPECT_DOUBLE_EQ(r.paper_train.a, 9.36);
  auto t3 = Catalog("table3", Options());
  ASSERT_TRUE(t3.ok());
  const Row& h = FindRow(t3->front(), "a_p = 0.5, a_r = 0.2");
  EXPECT_FLOAT_EQ(h.runs[0].config.env().a_p(), 0.5f);
  EXPECT_FLOAT_EQ(h.runs[0].config.env().a_r(), 0.2f);
  EXPECT_EQ(h.runs[0].config.env().reward(), "hint");
  EXPECT_EQ(h.runs.size(), 1u);
  // --sweep-seeds: every sweep row gets that many seeds, named like the hint rows' seeds.
  ASSERT_EQ(r.runs.size(), 3u);  // Table 2: 3 seeds by default
  EXPECT_EQ(r.runs[0].id, "t2-ethres0.2-s1");
  EXPECT_EQ(r.runs[2].id, "t2-ethres0.2-s3");
  EXPECT_EQ(r.runs[2].config.learner().seed(), 3u);
  CatalogOptions three = Options();
  three.table3_seeds = 3;
  auto t3s = Catalog("table3", three);
  ASSERT_TRUE(t3s.ok());
  EXPECT_EQ(FindRow(t3s->front(), "a_p = 0.5, a_r = 0.2").runs.size(), 3u);
}

TEST(ApplyPatchTest, MergesNamedFieldsAndNamesABadPatch) {
  ExperimentConfig c;
  c.mutable_learner()->set_lr(0.5f);
  ASSERT_TRUE(ApplyPatch("learner { seed: 9 }", &c).ok());
  EXPECT_EQ(c.learner().seed(), 9u);
  EXPECT_FLOAT_EQ(c.learner().lr(), 0.5f);  // untouched
  Status s = ApplyPatch("learner { no_such_field: 1 }", &c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no_such_field"), std::string::npos) << s.message();
}

class ResultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("camrl_report_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  // A finished run of config c as results/runs archives it (record, eval.json, config).
  fs::path Archive(const Experiment& e, const ExperimentConfig& c) {
    const fs::path archived = dir_ / "archive" / e.id;
    fs::create_directories(archived);
    RunRecord rec;
    rec.finished = true;
    EXPECT_TRUE(WriteRecord(archived.string(), rec).ok());
    std::ofstream(archived / "eval.json") << "{}";
    std::ofstream(archived / "experiment.pbtxt", std::ios::trunc) << config::ToText(c);
    return archived;
  }
  fs::path dir_;
};

TEST_F(ResultsTest, ReadsEvalJsonAndTheRecordAndDistrustsAFinishedRecordWithoutEvaluation) {
  RunRecord rec;
  rec.finished = true;
  rec.wall_s = 61;
  rec.attempts = 2;
  ASSERT_TRUE(WriteRecord(dir_.string(), rec).ok());
  auto r = ReadRunResult(dir_.string());
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->finished);  // no eval.json
  Write("eval.json",
        R"({"best_update": 85000, "test_note": "", "learned": {"method": "DDQN hint",
            "train": {"tilt_error_deg": 0.18, "pan_error_deg": 0.3, "mean_final_error": 0.001},
            "test": null}, "stay": {}})");
  r = ReadRunResult(dir_.string());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->finished);
  EXPECT_EQ(r->attempts, 2);
  EXPECT_DOUBLE_EQ(r->wall_s, 61);
  EXPECT_EQ(r->best_update, 85000);
  EXPECT_DOUBLE_EQ(r->train.value.b, 0.3);
  EXPECT_FALSE(r->test.present);
  Write("eval.json", "{ not json");
  EXPECT_FALSE(ReadRunResult(dir_.string()).ok());
}

TEST_F(ResultsTest, AFinishedRunCountsOnlyWhileItsConfigIsTheCatalogs) {
  auto t5 = Catalog("table5", Options());
  ASSERT_TRUE(t5.ok()) << t5.status().message();
  const Experiment& e = FindRow(t5->front(), "DDPG hint").runs.front();
  RunnerOptions o;
  o.runs_dir = (dir_ / "runs").string();
  o.archive_dir = (dir_ / "archive").string();
  o.data_dir = "/data/hpid";
  RunRecord rec;
  rec.finished = true;
  const fs::path archived = Archive(e, EffectiveConfig(e, o, 117));
  auto write_config = [&](ExperimentConfig c) {
    std::ofstream(archived / "experiment.pbtxt", std::ios::trunc) << config::ToText(c);
  };
  // Another domain, data path and restart policy: still the same experiment.
  ExperimentConfig c = EffectiveConfig(e, o, 117);
  c.mutable_data()->set_dir("/elsewhere/hpid");
  c.mutable_run()->set_restart_policy("never");
  write_config(c);
  EXPECT_EQ(ConfigDifference(e, o, archived.string()), "");
  EXPECT_EQ(ResultDir(o, e), archived.string());
  // Runs made with another learner thread count (the archive's, made before threads
  // existed, or another machine's) still count: threads change only float rounding.
  RunnerOptions threaded = o;
  threaded.learner_threads = 2;
  EXPECT_EQ(EffectiveConfig(e, threaded, 117).learner().threads(), 2u);
  EXPECT_EQ(EffectiveConfig(e, o, 117).learner().threads(), 0u);
  EXPECT_EQ(ConfigDifference(e, threaded, archived.string()), "");
  c.mutable_learner()->set_threads(1);
  write_config(c);
  EXPECT_EQ(ConfigDifference(e, o, archived.string()), "");
  // The catalog's budget changed since the run: it no longer counts, and runs again.
  c.mutable_learner()->set_total_updates(c.learner().total_updates() / 2);
  write_config(c);
  EXPECT_EQ(ConfigDifference(e, o, archived.string()), "learner");
  EXPECT_EQ(ResultDir(o, e), (dir_ / "runs" / e.id).string());
  EXPECT_EQ(CurrentResultDir(o, e), "");  // the tables show it as not run yet
  // ... also when the stale run is still in the run directory, not only in the archive.
  const fs::path run = dir_ / "runs" / e.id;
  fs::create_directories(run);
  ASSERT_TRUE(WriteRecord(run.string(), rec).ok());
  std::ofstream(run / "eval.json") << "{}";
  std::ofstream(run / "experiment.pbtxt") << config::ToText(c);
  EXPECT_EQ(CurrentResultDir(o, e), "");
  std::ofstream(run / "experiment.pbtxt", std::ios::trunc) << config::ToText(EffectiveConfig(e, o, 3));
  EXPECT_EQ(CurrentResultDir(o, e), run.string());
  auto nothing = SetAsideStaleRun(e, o);
  ASSERT_TRUE(nothing.ok());
  EXPECT_EQ(*nothing, "");
  // A run of another config, finished or not, is moved aside: its checkpoints must not be
  // resumed by the new config.
  std::ofstream(run / "ckpt-100.pb") << "old";
  std::ofstream(run / "experiment.pbtxt", std::ios::trunc) << config::ToText(c);
  ASSERT_TRUE(WriteRecord(run.string(), RunRecord{}).ok());
  auto moved = SetAsideStaleRun(e, o);
  ASSERT_TRUE(moved.ok()) << moved.status().ToString();
  EXPECT_NE(moved->find("moved to"), std::string::npos) << *moved;
  EXPECT_FALSE(fs::exists(run));
  EXPECT_TRUE(fs::exists(dir_ / "runs" / (e.id + ".stale") / "ckpt-100.pb"));
  fs::remove_all(run);
  c = EffectiveConfig(e, o, 0);
  c.mutable_env()->set_a_p(0.4f);
  write_config(c);
  EXPECT_EQ(ConfigDifference(e, o, archived.string()), "env");
  std::ofstream(archived / "experiment.pbtxt", std::ios::trunc) << "learner { no_such_field: 1 }";
  EXPECT_NE(ConfigDifference(e, o, archived.string()), "");
}

Result Finished(double a, double b) {
  Result r;
  r.finished = true;
  r.wall_s = 100;
  r.attempts = 1;
  r.train.present = true;
  r.train.value = {a, b};
  return r;
}

TEST(TableMarkdownTest, PaperBesideCamrlWithSpreadFindingsAndAbsentTestSplit) {
  auto t4 = Catalog("table4", Options());
  ASSERT_TRUE(t4.ok());
  const Table& t = t4->front();
  std::map<std::string, Result> results;
  results["dcs-ddqn-plain-s1"] = Finished(8, 12);
  results["dcs-ddqn-clipped-s1"] = Finished(1, 3);
  results["dcs-ddqn-hint-s1"] = Finished(0.2, 0.4);
  results["dcs-ddqn-hint-s2"] = Finished(0.4, 0.2);
  results["dcs-ddqn-hint-s3"] = Finished(0.3, 0.3);
  results["stay-dcs"] = Finished(29.43, 48.9);
  ReportContext ctx{"../shared/hpid", "01-10", "11-15", false, "camrl reproduce table4"};
  const std::string md = TableMarkdown(t, results, ctx);
  EXPECT_NE(md.find("| DDQN hint | 0.69 / 0.72 | 0.30 ± 0.10 / 0.30 ± 0.10 | 7.17 / 3.69 | absent | 3/3 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("absent from the data directory"), std::string::npos);
  EXPECT_NE(md.find("Plain worse than clipped worse than hint (train): holds"), std::string::npos) << md;
  EXPECT_NE(md.find("at least as good"), std::string::npos);
  EXPECT_NE(md.find("| Pose regression | 6.87 / 7.44 | not run yet |"), std::string::npos) << md;
  // A reversed order is reported as such, never hidden.
  results["dcs-ddqn-clipped-s1"] = Finished(9, 13);
  EXPECT_NE(TableMarkdown(t, results, ctx).find("does NOT hold"), std::string::npos);
  EXPECT_EQ(md.find("Smoke run"), std::string::npos);
  // A capped run says so before anything else.
  ctx.max_updates = 1000;
  const std::string capped = TableMarkdown(t, results, ctx);
  EXPECT_LT(capped.find("**Smoke run, not the paper's budget: every run was capped at 1000 updates"),
            capped.find("Generated by"))
      << capped;
}

// Table 5 has several faithful DDPG readings (paper text, authors' code); the findings check
// each of them, not only the first.
TEST(TableMarkdownTest, Table5FindingsCheckEveryFaithfulDdpgRow) {
  auto t5 = Catalog("table5", Options());
  ASSERT_TRUE(t5.ok());
  const Table& t = t5->front();
  std::map<std::string, Result> results;
  for (int s = 1; s <= 3; ++s) {
    const std::string k = "-s" + std::to_string(s);
    results["ccs-ddqn-hint" + k] = Finished(40, 12);
    results["ccs-ddpg-hint" + k] = Finished(70, 27);
    results["ccs-ddpg-hint-code" + k] = Finished(25, 8);
  }
  ReportContext ctx{"../shared/hpid", "01-10", "11-15", false, "camrl reproduce table5"};
  // The authors'-code row's second and third runs of each seed are still to come: the
  // finding counts runs, not seeds.
  EXPECT_NE(TableMarkdown(t, results, ctx).find("the shared trunk train 25.00 / 8.00 (3 runs) vs"),
            std::string::npos);
  for (int s = 1; s <= 3; ++s) {
    results["ccs-ddpg-hint-code-s" + std::to_string(s) + "-r2"] = Finished(34, 14);
    results["ccs-ddpg-hint-code-s" + std::to_string(s) + "-r3"] = Finished(28, 8);
  }
  const std::string md = TableMarkdown(t, results, ctx);
  EXPECT_NE(md.find("row \"DDPG hint\": does NOT hold"), std::string::npos) << md;
  EXPECT_NE(md.find(std::string("row \"") + kDdpgAuthorsCodeRow + "\": holds"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("row \"DDPG hint, paper text + the actor also trains the shared trunk\": not all "
                    "rows have run yet"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- DDPG hint train 70.00 / 27.00 (3 seeds) vs the paper's 27.37 / 11.66: WORSE"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("the shared trunk train 29.00 / 10.00 (3 seeds x 3 runs) vs the paper's 27.37 / "
                    "11.66: WORSE"),
            std::string::npos)
      << md;
  // Improvement rows are not faithful readings.
  EXPECT_EQ(md.find("row \"DDPG hint + TD3"), std::string::npos) << md;
}

TEST(TableMarkdownTest, SweepFindingsRankBothAndCallAFlatTopAPlateau) {
  auto t2 = Catalog("table2", Options());
  ASSERT_TRUE(t2.ok());
  const Table& t = t2->front();
  std::map<std::string, Result> results;
  const char* ids[] = {"0.01", "0.1", "0.2", "0.4", "0.6", "0.8", "1"};
  const double sums[] = {60, 38, 33, 35, 31, 34, 40};
  // Only seed 1 of each row finished: rows are ranked on what ran, a plateau is unresolved.
  for (int i = 0; i < 7; ++i) results[std::string("t2-ethres") + ids[i] + "-s1"] = Finished(sums[i] / 2, sums[i] / 2);
  ReportContext ctx{"../shared/hpid", "01-10", "11-15", false, "camrl reproduce table2"};
  std::string md = TableMarkdown(t, results, ctx);
  EXPECT_NE(md.find("- Best e_thres on the train split: e_thres = 0.6 (31.00); the paper's choice is e_thres = 0.2, "
                    "which camrl scores 33.00 (6.45% above the best)."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("camrl e_thres = 0.6 (31.00) < e_thres = 0.2 (33.00) < e_thres = 0.8 (34.00)"), std::string::npos) << md;
  EXPECT_NE(md.find("the paper e_thres = 0.2 (26.37) < e_thres = 0.4 (30.30)"), std::string::npos) << md;
  EXPECT_NE(md.find("- 4 rows lie within 15% of the best: e_thres = 0.2, e_thres = 0.4, e_thres = 0.6, e_thres = 0.8. "
                    "With one seed per row"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("run more seeds (`--table2-seeds 3`)"), std::string::npos) << md;
  EXPECT_EQ(md.find("standard errors"), std::string::npos) << md;
  // Three seeds of the best and of the paper's choice: the gap is weighed against them.
  // 0.6: sums 31, 30, 32 (mean 31); 0.2: 33, 31, 35 (mean 33); SE = sqrt(1/3 + 4/3) = 1.29.
  results["t2-ethres0.6-s2"] = Finished(15, 15);
  results["t2-ethres0.6-s3"] = Finished(16, 16);
  results["t2-ethres0.2-s2"] = Finished(15.5, 15.5);
  results["t2-ethres0.2-s3"] = Finished(17.5, 17.5);
  md = TableMarkdown(t, results, ctx);
  EXPECT_NE(md.find("- The gap from e_thres = 0.2 to the best, 2.00, is 1.55 standard errors over seeds (1.29): "
                    "within seed noise"),
            std::string::npos)
      << md;
  results["t2-ethres0.2-s2"] = Finished(20, 20);
  results["t2-ethres0.2-s3"] = Finished(20.5, 20.5);  // 0.2: 33, 40, 41 (mean 38), SE 2.58
  EXPECT_NE(TableMarkdown(t, results, ctx).find("larger than seed noise"), std::string::npos);
  // A clear best at the paper's choice: no comparison clause and no plateau.
  for (const char* k : {"-s1", "-s2", "-s3"}) results[std::string("t2-ethres0.2") + k] = Finished(5, 5);
  md = TableMarkdown(t, results, ctx);
  EXPECT_NE(md.find("on the train split: e_thres = 0.2 (10.00); the paper's choice is e_thres = 0.2.\n"), std::string::npos) << md;
  EXPECT_EQ(md.find("rows lie within"), std::string::npos) << md;
}

TEST(TableMarkdownTest, Table6SaysItsFindingNeedsTheTestSplit) {
  auto t6 = Catalog("table6", Options());
  ASSERT_TRUE(t6.ok());
  std::map<std::string, Result> results;
  results["dcs-ddqn-hint-noreg-s1"] = Finished(0.2, 0.3);
  ReportContext ctx{"../shared/hpid", "01-10", "11-15", false, "camrl reproduce table6"};
  const std::string md = TableMarkdown(t6->front(), results, ctx);
  EXPECT_NE(md.find("the train ranking above does not test the paper's finding"), std::string::npos) << md;
  ctx.test_present = true;
  EXPECT_EQ(TableMarkdown(t6->front(), results, ctx).find("does not test the paper's finding"), std::string::npos);
}

TEST(PersonsTest, LabelsAndPresence) {
  EXPECT_EQ(PersonsLabel({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}), "01-10");
  EXPECT_EQ(PersonsLabel({9, 1}), "01,09");
  EXPECT_FALSE(PersonsPresent("/nonexistent", {1}));
}

// A checkout holds only the archived results (no best.ckpt): the control-sequence figure
// keeps the PNGs drawn earlier from the same run, and never links another run's.
TEST_F(ResultsTest, ControlFiguresDrawnEarlierStayLinkedOnlyForTheRunThatDrewThem) {
  auto t4 = Catalog("table4", Options());
  ASSERT_TRUE(t4.ok()) << t4.status().message();
  Table t;
  t.target = "table4";
  t.unit_a = "tilt (deg)";
  t.unit_b = "pan (deg)";
  t.rows.push_back(FindRow(t4->front(), "DDQN hint"));
  const Experiment& e = t.rows[0].runs.front();
  RunnerOptions o;
  o.runs_dir = (dir_ / "runs").string();
  o.archive_dir = (dir_ / "archive").string();
  o.data_dir = "/data/hpid";
  o.exe = "/nonexistent/camrl";  // must not be started: there is no checkpoint to render
  const fs::path archived = Archive(e, EffectiveConfig(e, o, 0));
  std::ofstream(archived / "metrics.csv")
      << "update,env_steps,loss,mean_q,updates_per_s,eval_score,eval_a,eval_b,eval_mean_final_error,wall_s,"
         "eval_mean_episode_reward\n"
         "100,660,1.7,4.0,60.9,,,,,2.5,\n"
         "5000,5560,0.5,2.3,70.1,9.0,4.0,5.0,0.2,80.0,1.5\n"
         "10000,10560,0.4,2.1,70.3,3.0,1.0,2.0,0.1,160.0,2.5\n";
  ASSERT_EQ(CurrentResultDir(o, e), archived.string());
  const fs::path figures = dir_ / "figures";
  fs::create_directories(figures / "fig5_dcs");
  std::ofstream(figures / "fig5_dcs" / "episode_000.png") << "png";
  std::ofstream(figures / "fig5_dcs" / "source.txt") << e.id << "\n";
  auto md = WriteFigures(t, o, figures.string(), "figures/");
  ASSERT_TRUE(md.ok()) << md.status().ToString();
  EXPECT_NE(md->find("![](figures/fig5_dcs/episode_000.png)"), std::string::npos) << *md;
  EXPECT_NE(md->find("drawn earlier from " + e.id), std::string::npos) << *md;
  // Drawn from another run (or with no record of which): not linked, and said so.
  std::ofstream(figures / "fig5_dcs" / "source.txt", std::ios::trunc) << "dcs-ddqn-hint-s9\n";
  md = WriteFigures(t, o, figures.string(), "figures/");
  ASSERT_TRUE(md.ok()) << md.status().ToString();
  EXPECT_EQ(md->find("fig5_dcs/episode_000.png"), std::string::npos) << *md;
  EXPECT_NE(md->find("is not on this machine"), std::string::npos) << *md;
  fs::remove(figures / "fig5_dcs" / "source.txt");
  md = WriteFigures(t, o, figures.string(), "figures/");
  ASSERT_TRUE(md.ok());
  EXPECT_EQ(md->find("fig5_dcs/episode_000.png"), std::string::npos) << *md;
}

}  // namespace
}  // namespace camrl::report
