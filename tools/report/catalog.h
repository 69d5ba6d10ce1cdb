// What `camrl reproduce` runs: the paper's Tables 2-6 as rows
// of experiments, each experiment one `camrl run` of a config from deploy/configs patched
// with the row's settings, plus the rows that are evaluations only (Stay, pose regression).
// Improvement rows (beyond the paper) are extra rows; the faithful rows never change.
#ifndef CAMRL_TOOLS_REPORT_CATALOG_H_
#define CAMRL_TOOLS_REPORT_CATALOG_H_

#include <cmath>
#include <string>
#include <vector>

#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::report {

// A (a, b) pair: tilt / pan in degrees (DCS) or position / zoom in pixels (CCS).
struct Pair {
  double a = NAN, b = NAN;
  bool present() const { return std::isfinite(a) && std::isfinite(b); }
};

enum class RowKind { kRun, kStay, kPoseRegression };

// Table 5's DDPG row that follows the authors' code in every setting the paper and the authors' code
// name (gamma 0.1, 50k updates, ReLU, the actor also training the shared trunk); the DDPG
// figures (4 and 7) draw it.
inline constexpr char kDdpgAuthorsCodeRow[] =
    "DDPG hint, the authors' code: as above + the actor also trains the shared trunk";

// One `camrl run`. The id is the run directory's name and is unique across all tables:
// tables that share an experiment (Table 6's batch-norm row is Table 4's DDQN hint) share
// its id, so `reproduce all` runs it once.
struct Experiment {
  std::string id;
  std::string base;  // the deploy/configs file it was made from, for the report
  std::string patch;  // the text-format overrides merged onto the base ("" for none)
  ExperimentConfig config;
};

struct Row {
  std::string label;         // "DDQN hint", "e_thres = 0.2", ...
  RowKind kind = RowKind::kRun;
  bool improvement = false;  // an extra row beyond the paper
  Pair paper_train, paper_test;
  std::string env_kind;      // "dcs", "ccs", "ccs-cont" (Stay / pose rows evaluate it)
  // kRun: one per seed ("<id>-s<k>"), then, when repeats > 1, the same seeds' configs run
  // again ("<id>-s<k>-r<j>", j = 2..repeats): a run is not a function of its seeds, since
  // the actors and the learner interleave as the machine's load has them.
  std::vector<Experiment> runs;
  int repeats = 1;  // runs of each seed
};

struct Table {
  std::string target;  // "table2" ... "table6"
  std::string title;
  std::string unit_a, unit_b;  // "tilt (deg)", "pan (deg)"
  std::string protocol;        // how the rows were run, one paragraph
  std::vector<Row> rows;
};

struct CatalogOptions {
  std::string configs_dir = "deploy/configs";
  int seeds = 3;        // seeds of the hint rows (the issue asks for 3; others use one)
  // Seeds of every sweep row. Table 2 runs 3: its best e_thres is one of the paper's
  // findings, and its top rows lie closer together than one seed resolves. Table 3: one.
  int table2_seeds = 3;
  int table3_seeds = 1;
  // Runs of each seed of the authors'-code DDPG row (kDdpgAuthorsCodeRow), its mean taken
  // over all of them. The same three seeds run again gave 41.32 / 18.93 px where the first
  // runs gave 28.44 / 8.34 (docs/RESULTS.md), so one run per seed does not pin that row down.
  int ddpg_code_repeats = 3;
};

// "table2" ... "table6", or "all" (the five in order). Loads and validates every base
// config; errors name the file, the patch or the unknown target.
StatusOr<std::vector<Table>> Catalog(const std::string& target, const CatalogOptions& options);

// The names Catalog accepts, for --help and errors.
std::vector<std::string> Targets();

// The patch of seed k of a seeded row: "" for seed 1 (the base config's seeds), else the
// learner's, the actor's and the replay's seeds.
std::string SeedPatch(int seed);

// Merges `patch` (protobuf text format) onto `config`; fields not named keep their value.
Status ApplyPatch(const std::string& patch, ExperimentConfig* config);

}  // namespace camrl::report

#endif  // CAMRL_TOOLS_REPORT_CATALOG_H_
