#include "tools/report/catalog.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cstdio>

#include "common/config/config.h"

namespace camrl::report {
namespace {

// The paper's short runs of Tables 2 and 3: 100 episodes x 50 steps = 5,000 environment
// steps, of which the first 500 are the replay warm-up, so 4,500 updates. The exploration
// schedule is the paper's (per step), not rescaled: the paper does not say it was.
constexpr const char* kShortRun = "learner { total_updates: 4500 eval_every: 500 }";

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(' ');
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(' ') - a + 1);
}

// The learner settings in which the authors' code departs from the paper's text for DDPG
// (the paper's), plus `extra` learner fields.
std::string AuthorsCodeDdpg(const std::string& extra = "") {
  return "learner { gamma: 0.1 total_updates: 50000 activation: \"relu\" " +
         (extra.empty() ? "" : extra + " ") + "}";
}

class Builder {
 public:
  explicit Builder(const CatalogOptions& o) : o_(o) {}

  StatusOr<Experiment> Make(const std::string& id, const std::string& base, const std::string& patch) {
    Experiment e;
    e.id = id;
    e.base = base;
    e.patch = patch;
    const std::string path = o_.configs_dir + "/" + base;
    CAMRL_ASSIGN_OR_RETURN(e.config, config::LoadConfigUnvalidated(path));
    Status s = ApplyPatch(patch, &e.config);
    if (!s.ok()) return InvalidArgumentError("experiment " + id + " (" + path + "): " + s.message());
    e.config.set_name(id);
    return e;
  }

  // A row of `seeds` experiments "<id>-s<k>", then `repeats - 1` more rounds of the same
  // configs, "<id>-s<k>-r<j>" (so runs[0] stays seed 1's first run, the one figures draw).
  StatusOr<Row> Seeded(const std::string& label, const std::string& id, const std::string& base,
                       const std::string& patch, int seeds, Pair train, Pair test, bool improvement = false,
                       int repeats = 1) {
    Row r;
    r.label = label;
    r.improvement = improvement;
    r.paper_train = train;
    r.paper_test = test;
    r.repeats = repeats;
    for (int j = 1; j <= repeats; ++j) {
      for (int s = 1; s <= seeds; ++s) {
        const std::string run = id + "-s" + std::to_string(s) + (j == 1 ? "" : "-r" + std::to_string(j));
        CAMRL_ASSIGN_OR_RETURN(Experiment e, Make(run, base, Trim(patch + " " + SeedPatch(s))));
        r.env_kind = e.config.env().kind();
        r.runs.push_back(std::move(e));
      }
    }
    return r;
  }

  const CatalogOptions& options() const { return o_; }

 private:
  const CatalogOptions& o_;
};

Row Baseline(const std::string& label, RowKind kind, const std::string& env, Pair train, Pair test) {
  Row r;
  r.label = label;
  r.kind = kind;
  r.env_kind = env;
  r.paper_train = train;
  r.paper_test = test;
  return r;
}

// The improvement rows: each the faithful hint config with one change, from its own config
// file in deploy/configs (dcs_hint_<id>.pbtxt / ccs_hint_<id>.pbtxt) or as a patch.
struct Improvement {
  const char* label;
  const char* id;
  bool own_config;    // deploy/configs/<sim>_hint_<id>.pbtxt
  const char* patch;  // else merged onto <sim>_hint.pbtxt
  bool seeded = false;  // run the hint rows' seeds (`--seeds`), not one
};
constexpr Improvement kImprovements[] = {
    {"DDQN hint + dueling head", "dueling", true, ""},
    {"DDQN hint + random-shift augmentation (DrQ)", "augment", true, ""},
    {"DDQN hint + Adam", "adam", false, "learner { optimizer: \"adam\" }"},
    // Evaluates (so selects) the target network, the Polyak average of the online one over
    // ~1/tau = 1,000 updates; training and the actors' exploration are unchanged.
    {"DDQN hint, evaluating the Polyak-averaged target network", "polyak", false,
     "learner { eval_target: true }"},
    // Evaluates (so selects) an evaluation-only moving average of the online network over
    // ~10,000 updates, longer than the target's; training and exploration are unchanged.
    // Its first CCS seed beat every faithful seed on both numbers, so it runs the hint rows'
    // seeds: a claim against a 3-seed spread needs one of its own.
    {"DDQN hint, evaluating a 10,000-update moving average", "ema", false,
     "learner { eval_ema_tau: 0.0001 }", true},
};

StatusOr<Row> ImprovementRow(Builder& b, const Improvement& imp, const std::string& sim, int seeds) {
  const std::string base = imp.own_config ? sim + "_hint_" + imp.id + ".pbtxt" : sim + "_hint.pbtxt";
  return b.Seeded(imp.label, sim + "-ddqn-hint-" + imp.id, base, imp.patch, imp.seeded ? seeds : 1, {}, {}, true);
}

StatusOr<Table> Table2(Builder& b, int seeds) {
  Table t{"table2", "Table 2: DCS, clipping threshold e_thres (clipped reward, short runs)", "tilt (deg)",
          "pan (deg)",
          "DDQN with the clipped reward on DCS, the paper's short runs (100 episodes x 50 steps: 4,500 "
          "updates after the 500-step warm-up), the mean of the seeds (`--table2-seeds`), evaluated on "
          "the train split (the paper tuned on it). e_thres = 1 is the plain reward.",
          {}};
  const double th[] = {0.01, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0};
  const Pair paper[] = {{26.94, 39.36}, {15.99, 29.76}, {9.36, 17.01}, {10.71, 19.59},
                        {12.87, 24.21}, {16.47, 29.46}, {19.11, 34.32}};
  for (int i = 0; i < 7; ++i) {
    const std::string v = Fmt("%g", th[i]);
    CAMRL_ASSIGN_OR_RETURN(Row r, b.Seeded("e_thres = " + v, "t2-ethres" + v, "dcs_clipped.pbtxt",
                                           std::string(kShortRun) + " env { e_thres: " + v + " }", seeds,
                                           paper[i], {}));
    t.rows.push_back(std::move(r));
  }
  return t;
}

StatusOr<Table> Table3(Builder& b, int seeds) {
  Table t{"table3", "Table 3: DCS, hint penalty a_p and bonus a_r (hint reward, short runs)", "tilt (deg)",
          "pan (deg)",
          "DDQN with the hint reward (e_thres = 0.2) on DCS, the paper's short runs (4,500 updates), "
          "one seed unless `--table3-seeds`, train split.",
          {}};
  const double ap[] = {0.15, 0.2, 0.3, 0.4, 0.25, 0.3, 0.4, 0.5, 0.6, 0.45, 0.5, 0.6};
  const double ar[] = {0.1, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4, 0.4, 0.4};
  const Pair paper[] = {{11.70, 15.27}, {10.56, 14.46}, {11.73, 20.58}, {11.25, 21.06},
                        {9.54, 11.94},  {8.97, 14.37},  {5.94, 8.55},   {5.43, 7.59},
                        {5.67, 9.36},   {6.72, 13.23},  {7.92, 11.37},  {7.05, 13.20}};
  for (int i = 0; i < 12; ++i) {
    const std::string p = Fmt("%g", ap[i]), r = Fmt("%g", ar[i]);
    CAMRL_ASSIGN_OR_RETURN(Row row, b.Seeded("a_p = " + p + ", a_r = " + r, "t3-ap" + p + "-ar" + r,
                                             "dcs_hint.pbtxt",
                                             std::string(kShortRun) + " env { a_p: " + p + " a_r: " + r + " }",
                                             seeds, paper[i], {}));
    t.rows.push_back(std::move(row));
  }
  return t;
}

StatusOr<Table> Table4(Builder& b, int seeds) {
  Table t{"table4", "Table 4: DCS (drone control)", "tilt (deg)", "pan (deg)",
          "DDQN, 100,000 updates (one per environment step), the best train-split evaluation kept "
          "(every 5,000 updates, 500 fixed episodes); hint rows are the mean of the seeds, the "
          "others one seed. Pose regression: the same CNN trained supervised on the train persons "
          "(camrl train-pose), then one grid step per action toward the predicted frontal pose.",
          {}};
  t.rows.push_back(Baseline("Stay", RowKind::kStay, "dcs", {29.94, 48.24}, {29.37, 48.93}));
  t.rows.push_back(Baseline("Pose regression", RowKind::kPoseRegression, "dcs", {6.87, 7.44}, {14.07, 12.18}));
  CAMRL_ASSIGN_OR_RETURN(Row plain, b.Seeded("DDQN plain", "dcs-ddqn-plain", "dcs_plain.pbtxt", "", 1,
                                             {8.34, 12.00}, {13.92, 19.62}));
  CAMRL_ASSIGN_OR_RETURN(Row clipped, b.Seeded("DDQN clipped", "dcs-ddqn-clipped", "dcs_clipped.pbtxt", "", 1,
                                               {0.90, 3.42}, {10.47, 8.31}));
  CAMRL_ASSIGN_OR_RETURN(Row hint, b.Seeded("DDQN hint", "dcs-ddqn-hint", "dcs_hint.pbtxt", "", seeds,
                                            {0.69, 0.72}, {7.17, 3.69}));
  t.rows.push_back(std::move(plain));
  t.rows.push_back(std::move(clipped));
  t.rows.push_back(std::move(hint));
  for (const Improvement& imp : kImprovements) {
    CAMRL_ASSIGN_OR_RETURN(Row r, ImprovementRow(b, imp, "dcs", seeds));
    t.rows.push_back(std::move(r));
  }
  return t;
}

StatusOr<Table> Table5(Builder& b, int seeds) {
  Table t{"table5", "Table 5: CCS (camera control)", "position (px)", "zoom (px)",
          "DDQN on the discrete CCS and DDPG on the continuous CCS, 100,000 updates as the paper "
          "says (the authors'-code rows: DDPG with the code's gamma 0.1, 50,000 updates and ReLU; all but "
          "the first of them also with the code's actor training the shared trunk, and some with more of "
          "keras-rl's DDPGAgent, as their labels say: its update order, its unclipped noisy action, its "
          "lock-step loop, `run { lockstep: true }`, in which actor and learner take turns and a run is a "
          "function of its seeds); best "
          "train-split evaluation kept; hint rows are the mean of the seeds, the others one seed; the "
          "authors'-code row runs each seed more than once (`--ddpg-code-runs`; without lock-step the "
          "same seed does not give the same run) and is the mean of all its runs.",
          {}};
  t.rows.push_back(Baseline("Stay", RowKind::kStay, "ccs", {170.81, 39.61}, {166.33, 39.46}));
  CAMRL_ASSIGN_OR_RETURN(Row plain, b.Seeded("DDQN plain", "ccs-ddqn-plain", "ccs_plain.pbtxt", "", 1,
                                             {151.21, 23.43}, {148.47, 22.92}));
  CAMRL_ASSIGN_OR_RETURN(Row clipped, b.Seeded("DDQN clipped", "ccs-ddqn-clipped", "ccs_clipped.pbtxt", "", 1,
                                               {93.09, 19.27}, {88.00, 17.31}));
  CAMRL_ASSIGN_OR_RETURN(Row hint, b.Seeded("DDQN hint", "ccs-ddqn-hint", "ccs_hint.pbtxt", "", seeds,
                                            {48.60, 14.09}, {40.41, 11.66}));
  CAMRL_ASSIGN_OR_RETURN(Row ddpg, b.Seeded("DDPG hint", "ccs-ddpg-hint", "ccs_cont_hint.pbtxt", "", seeds,
                                            {27.37, 11.66}, {24.27, 11.42}));
  // The authors' code trains DDPG with gamma 0.1 for 50,000 updates, and its networks use
  // ReLU, where the paper says 0.95, 100,000 and ELU: both are run, with the
  // same seeds.
  // The paper's text says the actor and critic share the trunk; in the authors' Keras model
  // sharing means both losses train it (see the ccs-ddpg-hint-code row below). This row is
  // the paper-text DDPG with that reading.
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_trunk, b.Seeded("DDPG hint, paper text + the actor also trains the shared trunk",
                                                  "ccs-ddpg-hint-trunk", "ccs_cont_hint.pbtxt",
                                                  "learner { actor_trains_trunk: true }", seeds,
                                                  {27.37, 11.66}, {24.27, 11.42}));
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_code, b.Seeded("DDPG hint, the code's gamma 0.1, 50k updates, ReLU; critic-only trunk",
                                                 "ccs-ddpg-hint-g01", "ccs_cont_hint.pbtxt",
                                                 AuthorsCodeDdpg(), seeds,
                                                 {27.37, 11.66}, {24.27, 11.42}));
  // The authors' Keras model also lets the actor's policy gradient train the shared trunk
  // (its actor model's weights include the shared layers; rl_control/models.py), which the
  // row above does not: this row adds that, so it is the authors' code in every setting
  // the paper and the authors' code name.
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_code_trunk,
                         b.Seeded(kDdpgAuthorsCodeRow,
                                  "ccs-ddpg-hint-code", "ccs_cont_hint.pbtxt",
                                  AuthorsCodeDdpg("actor_trains_trunk: true"),
                                  seeds, {27.37, 11.66}, {24.27, 11.42}, false,
                                  b.options().ddpg_code_repeats));
  // keras-rl's DDPGAgent.backward, which the authors trained with, steps the critic before
  // it takes the actor's policy gradient (learner.critic_steps_first); camrl's default takes
  // both at the same parameters. This row adds that order to the one above.
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_keras,
                         b.Seeded("DDPG hint, the authors' code + keras-rl's order: the critic steps before the actor",
                                  "ccs-ddpg-hint-keras", "ccs_cont_hint.pbtxt",
                                  AuthorsCodeDdpg("actor_trains_trunk: true critic_steps_first: true"),
                                  seeds, {27.37, 11.66}, {24.27, 11.42}));
  // The last difference from keras-rl's DDPGAgent: it sends the noisy action to the env and
  // the replay unclipped (actor.clip_noisy_action false). With the two rows above, every
  // setting of the authors' trainer that camrl knows of.
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_unclipped,
                         b.Seeded("DDPG hint, the authors' code, keras-rl's order + the noisy action unclipped",
                                  "ccs-ddpg-hint-unclipped", "ccs_cont_hint.pbtxt",
                                  AuthorsCodeDdpg("actor_trains_trunk: true critic_steps_first: true") +
                                      " actor { clip_noisy_action: false }",
                                  seeds, {27.37, 11.66}, {24.27, 11.42}));
  // keras-rl's fit() is one loop: an env step, then an update on a replay that holds it,
  // and the next action from the updated weights. camrl's actor and learner overlap and
  // drift by up to error_buffer / batch = 64 steps, however the load has them, which is why
  // the authors'-code row above runs each seed more than once. run.lockstep makes them take
  // turns as that loop does (lockstep_test); a run is then a function of its seeds, so
  // these rows run each seed once.
  auto with_lockstep = [](const std::string& learner_extra, const std::string& actor_extra) {
    return AuthorsCodeDdpg("actor_trains_trunk: true requests_in_flight: 1" + learner_extra) +
           " replay { chunk_length: 1 error_buffer: 32 } actor { act_before_weights: false" + actor_extra +
           " } run { lockstep: true }";
  };
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_lockstep,
                         b.Seeded("DDPG hint, the authors' code in keras-rl's lock-step loop: one update per env "
                                  "step, each action from the newest weights",
                                  "ccs-ddpg-hint-lockstep", "ccs_cont_hint.pbtxt", with_lockstep("", ""), seeds,
                                  {27.37, 11.66}, {24.27, 11.42}));
  // And every setting of keras-rl's DDPGAgent together: its order, its unclipped noise and
  // its loop.
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_keras_lockstep,
                         b.Seeded("DDPG hint, the authors' code, keras-rl's order, unclipped noise and lock-step loop",
                                  "ccs-ddpg-hint-keras-lockstep", "ccs_cont_hint.pbtxt",
                                  with_lockstep(" critic_steps_first: true", " clip_noisy_action: false"), seeds,
                                  {27.37, 11.66}, {24.27, 11.42}));
  // One more of keras-rl's settings, found by tests/reference/update_crosscheck.py: its
  // critic loss is 0.5 * mean (Q - y)^2 (learner.critic_half_mse), camrl's mean (Q - y)^2.
  // RMSProp's steps differ only through its epsilon, which the early trunk gradients make
  // matter. With it, this row's learner is keras-rl's update, to rounding.
  CAMRL_ASSIGN_OR_RETURN(Row ddpg_keras_full,
                         b.Seeded("DDPG hint, the authors' code, keras-rl's order, unclipped noise, lock-step loop "
                                  "and critic loss 0.5 (Q - y)^2",
                                  "ccs-ddpg-hint-keras-full", "ccs_cont_hint.pbtxt",
                                  with_lockstep(" critic_steps_first: true critic_half_mse: true",
                                                " clip_noisy_action: false"),
                                  seeds, {27.37, 11.66}, {24.27, 11.42}));
  t.rows.push_back(std::move(plain));
  t.rows.push_back(std::move(clipped));
  t.rows.push_back(std::move(hint));
  t.rows.push_back(std::move(ddpg));
  t.rows.push_back(std::move(ddpg_trunk));
  t.rows.push_back(std::move(ddpg_code));
  t.rows.push_back(std::move(ddpg_code_trunk));
  t.rows.push_back(std::move(ddpg_keras));
  t.rows.push_back(std::move(ddpg_unclipped));
  t.rows.push_back(std::move(ddpg_lockstep));
  t.rows.push_back(std::move(ddpg_keras_lockstep));
  t.rows.push_back(std::move(ddpg_keras_full));
  for (const Improvement& imp : kImprovements) {
    CAMRL_ASSIGN_OR_RETURN(Row r, ImprovementRow(b, imp, "ccs", seeds));
    t.rows.push_back(std::move(r));
  }
  // The two DDQN changes that beat every faithful CCS seed on both numbers, together:
  // random-shift augmentation (training) and the 10,000-update moving average (evaluation
  // only). CCS only: on DCS the errors are already below one degree. The hint rows' seeds.
  CAMRL_ASSIGN_OR_RETURN(Row augment_ema,
                         b.Seeded("DDQN hint + random-shift augmentation (DrQ), evaluating a 10,000-update "
                                  "moving average",
                                  "ccs-ddqn-hint-augment-ema", "ccs_hint_augment.pbtxt",
                                  "learner { eval_ema_tau: 0.0001 }", seeds, {}, {}, true));
  t.rows.push_back(std::move(augment_ema));
  // DDPG's own improvement: TD3's three changes (twin critics, target-policy smoothing,
  // delayed actor steps) on the faithful DDPG config, same budget and noise schedule.
  CAMRL_ASSIGN_OR_RETURN(Row td3, b.Seeded("DDPG hint + TD3 (twin critics, target smoothing, delayed actor)",
                                           "ccs-ddpg-hint-td3", "ccs_cont_hint.pbtxt",
                                           "learner { td3: true }", 1, {}, {}, true));
  t.rows.push_back(std::move(td3));
  // The faithful DDPG gets worse once its action noise has annealed to 0.01: with a
  // 10,000-transition replay the critic then sees almost only the policy's own actions.
  // This row keeps the noise at its starting 0.1 (exploration only; evaluation is greedy).
  CAMRL_ASSIGN_OR_RETURN(Row noise, b.Seeded("DDPG hint + action noise kept at 0.1",
                                             "ccs-ddpg-hint-noise01", "ccs_cont_hint.pbtxt",
                                             "actor { noise_end: 0.1 }", 1, {}, {}, true));
  t.rows.push_back(std::move(noise));
  // The authors'-code DDPG seed 3 ends every episode with its zoom command at tanh = -1,
  // where the policy gradient through tanh is ~0. This row tests whether saturation is the
  // cause: a small penalty on the actor's pre-tanh output (learner.actor_preact_penalty),
  // same budget and noise as the row it builds on, one seed like the other DDPG variants.
  // Measured (docs/RESULTS.md): it keeps a_z near -0.9, off the bound, and z still pins.
  CAMRL_ASSIGN_OR_RETURN(Row preact, b.Seeded("DDPG hint, authors' code + pre-tanh penalty 1e-3",
                                              "ccs-ddpg-hint-g01-preact", "ccs_cont_hint.pbtxt",
                                              AuthorsCodeDdpg("actor_preact_penalty: 0.001"),
                                              1, {}, {}, true));
  t.rows.push_back(std::move(preact));
  // Changes on the DDPG that follows the authors' code (its actor training the trunk too),
  // three seeds each, since that row's seeds spread by 6 px.
  struct CodeDdpgVariant {
    const char* label;
    const char* id;
    const char* learner;     // added to the authors'-code learner settings
    const char* other = "";  // other sections' changes
  };
  const CodeDdpgVariant variants[] = {
      // Random-shift augmentation, the best DDQN change on CCS (Tables 4-5).
      {"DDPG hint, the authors' code + random-shift augmentation (DrQ)", "ccs-ddpg-hint-code-augment",
       "augment: \"shift\""},
      // Its evaluations swing by up to 2x between neighbours 5,000 updates apart; the target
      // actor-critic averages the online one over ~1/tau = 1,000 updates. This row evaluates
      // (so selects) the target; training and exploration are unchanged.
      {"DDPG hint, the authors' code, evaluating the Polyak-averaged target actor",
       "ccs-ddpg-hint-code-polyak", "eval_target: true"},
      // The critic's RMSProp at 1e-3 instead of 1e-2: the critic's step also moves the shared
      // trunk, and the evaluations' swings suggest it moves too far.
      {"DDPG hint, the authors' code + critic learning rate 1e-3", "ccs-ddpg-hint-code-clr3",
       "critic_lr: 0.001"},
      // The swings outlast the target's ~1,000-update average; an evaluation-only moving
      // average over ~10,000 updates spans them. Training and exploration are unchanged.
      {"DDPG hint, the authors' code, evaluating a 10,000-update moving average",
       "ccs-ddpg-hint-code-ema", "eval_ema_tau: 0.0001"},
      // A third of its seeds pin the zoom at z = 64: every a_z < 0 gives the same next state
      // there, and the noise around a pinned a_z (sigma 0.1 -> 0.01) never reaches a_z > 0,
      // so the critic never sees a zoom-out at the clamp (docs/RESULTS.md). Ape-X-style
      // fixed per-actor noise, log-spaced over 4 actors from 0.5 down to the schedule's
      // final 0.01, keeps one actor exploring that far. Same updates and env steps in all
      // (one update per env step, summed over the actors); the default loop, since lock-step
      // has one actor.
      {"DDPG hint, the authors' code + Ape-X-style per-actor noise (4 actors, sigma 0.5 to 0.01)",
       "ccs-ddpg-hint-code-apex", "", " actor { apex_noise: true apex_noise_max: 0.5 } run { actors: 4 }"},
      // A lock-step run's zoom pins within its first 250 updates (docs/RESULTS.md), while the
      // critic has seen little more than the warm-up's near-zero actions: the actor follows
      // the sign of dQ/da_z before the critic knows where that sign depends on the zoom. Here
      // the first 5,000 of the 50,000 updates step the critic only (keras-rl's
      // nb_steps_warmup_actor, past its critic warm-up); the budget is the same.
      {"DDPG hint, the authors' code + critic-only first 5,000 updates (actor warm-up)",
       "ccs-ddpg-hint-code-actorwarmup", "actor_warmup_updates: 5000"},
  };
  for (const CodeDdpgVariant& v : variants) {
    CAMRL_ASSIGN_OR_RETURN(Row r, b.Seeded(v.label, v.id, "ccs_cont_hint.pbtxt",
                                           AuthorsCodeDdpg(std::string("actor_trains_trunk: true ") + v.learner) +
                                               v.other,
                                           seeds, {}, {}, true));
    t.rows.push_back(std::move(r));
  }
  return t;
}

StatusOr<Table> Table6(Builder& b, int seeds) {
  Table t{"table6", "Table 6: DCS, regularisation of the CNN (DDQN hint)", "tilt (deg)", "pan (deg)",
          "DDQN hint on DCS, 100,000 updates, with the four regularisation variants of the CNN "
          "(dropout p = 0.2); the paper reports the test split only. The batch-norm row is Table "
          "4's DDQN hint (same runs, mean of the seeds); the others one seed.",
          {}};
  struct V {
    const char* label;
    const char* id;
    const char* reg;
    Pair test;
  };
  const V v[] = {{"none", "dcs-ddqn-hint-noreg", "none", {13.59, 6.24}},
                 {"dropout (p = 0.2)", "dcs-ddqn-hint-dropout", "dropout", {10.56, 5.34}},
                 {"batch norm (the paper's choice)", "dcs-ddqn-hint", "batchnorm", {7.17, 3.69}},
                 {"batch norm + dropout", "dcs-ddqn-hint-bndropout", "batchnorm+dropout", {10.20, 7.26}}};
  for (const V& x : v) {
    const bool faithful = std::string(x.reg) == "batchnorm";
    const std::string patch = faithful ? "" : std::string("learner { regularisation: \"") + x.reg + "\" }";
    CAMRL_ASSIGN_OR_RETURN(Row r, b.Seeded(x.label, x.id, "dcs_hint.pbtxt", patch, faithful ? seeds : 1, {}, x.test));
    t.rows.push_back(std::move(r));
  }
  return t;
}

}  // namespace

std::string SeedPatch(int seed) {
  if (seed == 1) return "";  // seed 1 is the base config, unchanged
  return "learner { seed: " + std::to_string(seed) + " } actor { seed: " + std::to_string(seed) +
         " } replay { seed: " + std::to_string(6 + seed) + " }";
}

Status ApplyPatch(const std::string& patch, ExperimentConfig* config) {
  if (patch.find_first_not_of(" \t\n") == std::string::npos) return Status::Ok();
  google::protobuf::TextFormat::Parser parser;
  struct Collector : google::protobuf::io::ErrorCollector {
    std::string first;
    void AddError(int line, int column, const std::string& message) override {
      if (first.empty()) first = "patch '" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + "': " + message;
    }
  } errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.MergeFromString(patch, config)) {
    return InvalidArgumentError((errors.first.empty() ? std::string("patch does not parse") : errors.first) +
                                " in '" + patch + "'");
  }
  return Status::Ok();
}

std::vector<std::string> Targets() { return {"table2", "table3", "table4", "table5", "table6", "all"}; }

StatusOr<std::vector<Table>> Catalog(const std::string& target, const CatalogOptions& options) {
  if (options.seeds < 1) return InvalidArgumentError("seeds must be >= 1");
  if (options.table2_seeds < 1 || options.table3_seeds < 1) {
    return InvalidArgumentError("table2_seeds and table3_seeds must be >= 1");
  }
  Builder b(options);
  std::vector<Table> out;
  const bool all = target == "all";
  if (all || target == "table2") { CAMRL_ASSIGN_OR_RETURN(Table t, Table2(b, options.table2_seeds)); out.push_back(std::move(t)); }
  if (all || target == "table3") { CAMRL_ASSIGN_OR_RETURN(Table t, Table3(b, options.table3_seeds)); out.push_back(std::move(t)); }
  if (all || target == "table4") { CAMRL_ASSIGN_OR_RETURN(Table t, Table4(b, options.seeds)); out.push_back(std::move(t)); }
  if (all || target == "table5") { CAMRL_ASSIGN_OR_RETURN(Table t, Table5(b, options.seeds)); out.push_back(std::move(t)); }
  if (all || target == "table6") { CAMRL_ASSIGN_OR_RETURN(Table t, Table6(b, options.seeds)); out.push_back(std::move(t)); }
  if (out.empty()) {
    return InvalidArgumentError("unknown target '" + target +
                                "': use table2, table3, table4, table5, table6 or all");
  }
  return out;
}

}  // namespace camrl::report
