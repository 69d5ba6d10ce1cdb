// camrl kfold --config FILE --data DIR: person-level k-fold cross-validation of one config
// through the real system, resumable (tools/report/kfold.h, runner.h).
//
// A command of its own rather than a `camrl reproduce --folds`: reproduce runs the paper's
// fixed catalog of tables; k-fold takes any one config and writes a table of its own.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "common/cli/commands.h"
#include "tools/run/run_process.h"
#include "common/config/config.h"
#include "common/data/dataset.h"
#include "common/data/synth.h"
#include "common/nn/thread_pool.h"
#include "tools/report/kfold.h"
#include "tools/report/runner.h"

namespace camrl::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_kfold_signal{0};
extern "C" void OnKfoldSignal(int sig) { g_kfold_signal.store(sig); }

struct KfoldArgs {
  std::string config;
  std::string data;
  std::string runs;  // default runs/kfold/<name>
  std::string out;   // default <runs>/kfold.md
  int folds = 5;
  int seeds = 1;
  int jobs = 0;
  int threads = 0;
  int domain_base = 100;
  long long max_updates = 0;
  bool report_only = false;
};

// --data, or for a synthetic config without one the set it describes, written once into
// <runs>/data.
StatusOr<std::string> DataDir(const KfoldArgs& a, const ExperimentConfig& config) {
  if (!a.data.empty()) {
    if (!fs::is_directory(a.data)) return NotFoundError("--data " + a.data + ": no such directory");
    return fs::absolute(a.data).lexically_normal().string();
  }
  if (!config.data().dir().empty()) return fs::absolute(config.data().dir()).lexically_normal().string();
  if (!config.data().synthetic()) {
    return InvalidArgumentError("--data DIR is required: the config names no data.dir and is not synthetic");
  }
  const fs::path dir = fs::absolute(fs::path(a.runs) / "data").lexically_normal();
  if (!fs::exists(dir / ".complete")) {
    data::SynthOptions o;
    o.persons = static_cast<int>(config.data().synthetic_persons());
    o.seed = config.data().synthetic_seed();
    CAMRL_RETURN_IF_ERROR(data::WriteSyntheticHpid(dir.string(), o).WithContext("synthetic data"));
    std::ofstream(dir / ".complete") << "written by camrl kfold\n";
  }
  return dir.string();
}

Status Kfold(KfoldArgs a, const std::string& command) {
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, config::LoadConfigUnvalidated(a.config));
  if (!a.data.empty()) config.mutable_data()->set_dir(a.data);
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/!a.report_only).WithContext(a.config));
  if (a.runs.empty()) a.runs = "runs/kfold/" + config.name();
  if (a.out.empty()) a.out = (fs::path(a.runs) / "kfold.md").string();
  const std::string label = fs::path(a.config).filename().string();
  CAMRL_ASSIGN_OR_RETURN(std::vector<report::FoldRun> runs, report::FoldExperiments(config, label, a.folds, a.seeds));

  report::RunnerOptions ro;
  CAMRL_ASSIGN_OR_RETURN(ro.exe, SelfExecutable());
  const std::vector<int> train = config::TrainPersons(config);
  if (!a.report_only) {
    CAMRL_ASSIGN_OR_RETURN(ro.data_dir, DataDir(a, config));
    if (!report::PersonsPresent(ro.data_dir, train)) {
      return NotFoundError("data " + ro.data_dir + " lacks some of the train persons " +
                           data::FormatPersonList(train) + " (PersonNN directories)");
    }
  }
  ro.runs_dir = a.runs;
  const int cores = nn::AvailableCores();
  ro.jobs = a.jobs > 0 ? a.jobs : 1;
  ro.learner_threads = a.threads > 0 ? a.threads : std::max(1, cores / ro.jobs);
  ro.domain_base = a.domain_base;
  ro.max_updates = a.max_updates;
  ro.stop = &g_kfold_signal;
  std::signal(SIGINT, OnKfoldSignal);
  std::signal(SIGTERM, OnKfoldSignal);

  std::printf("kfold %s: %d folds of the train persons %s x %d seed%s = %zu runs, data %s, runs in %s\n",
              config.name().c_str(), a.folds, data::FormatPersonList(train).c_str(), a.seeds, a.seeds == 1 ? "" : "s",
              runs.size(), a.report_only ? "(not read)" : ro.data_dir.c_str(), a.runs.c_str());
  for (int k = 0; k < a.folds; ++k) {
    std::printf("  fold %d: val persons %s\n", k + 1, data::FormatPersonList(runs[k].val_persons).c_str());
  }
  std::fflush(stdout);
  if (!a.report_only) {
    std::vector<const report::Experiment*> experiments;
    for (const report::FoldRun& r : runs) experiments.push_back(&r.experiment);
    CAMRL_RETURN_IF_ERROR(report::RunExperiments(experiments, ro));
  }

  std::vector<report::Result> results;
  for (const report::FoldRun& r : runs) {
    const std::string dir = report::CurrentResultDir(ro, r.experiment);
    if (dir.empty()) {
      results.emplace_back();
      continue;
    }
    CAMRL_ASSIGN_OR_RETURN(report::Result result, report::ReadRunResult(dir));
    results.push_back(result);
  }
  const bool dcs = config.env().kind() == "dcs";
  std::string header = "# Person-level k-fold: " + config.name() + " (" + label + ")\n\n" +
                       "Each fold of the train persons is held out in turn as the validation split "
                       "(data.val_persons: the actors never see it, model selection looks only at it); "
                       "Val is the held-out persons' figure of best.ckpt, Train the training persons'.\n\n" +
                       "Command: `" + command + "`";
  if (a.max_updates > 0) header += " (budget capped at " + std::to_string(a.max_updates) + " updates: not the config's)";
  header += "\n\n";
  const std::string md = report::KfoldMarkdown(runs, results, dcs ? "tilt" : "position", dcs ? "pan" : "zoom", header) +
                         "\nUnits: " + (dcs ? "degrees." : "pixels.") + "\n";
  const fs::path out(a.out);
  std::error_code ec;
  if (out.has_parent_path()) fs::create_directories(out.parent_path(), ec);
  fs::path json_path = out;
  json_path.replace_extension(".json");
  for (const auto& [path, text] : {std::pair{out, md}, std::pair{json_path, report::KfoldJson(runs, results)}}) {
    std::ofstream f(path, std::ios::trunc);
    f << text;
    if (!f) return InternalError(path.string() + ": cannot write");
  }
  std::printf("\n%s\nkfold: wrote %s and %s\n", md.c_str(), out.string().c_str(), json_path.string().c_str());
  return Status::Ok();
}

}  // namespace

void AddKfoldCommand(CLI::App& app) {
  auto a = std::make_shared<KfoldArgs>();
  CLI::App* cmd = app.add_subcommand(
      "kfold",
      "Person-level k-fold cross-validation of one config: each fold of the train persons held out in turn as "
      "data.val_persons, one run per fold and seed through the real system, resumably; writes a table of "
      "held-out errors with their mean and spread");
  cmd->add_option("--config", a->config, "the experiment config (its train persons are cut into folds)")->required();
  CLI::Option* data_opt = cmd->add_option(
      "--data", a->data, "HPID-layout data directory (default: the config's data.dir, or for a synthetic config the "
                         "set it describes, written into RUNS/data)");
  cmd->add_option("--folds", a->folds, "folds of the train persons (contiguous blocks, e.g. 5 folds of 2 over 01-10)")
      ->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "runs of each fold, seeds 1..N")->capture_default_str()->check(CLI::Range(1, 10));
  cmd->add_option("--runs", a->runs, "one run directory per fold and seed (default runs/kfold/NAME; resume state)");
  cmd->add_option("--out", a->out, "the Markdown table (default RUNS/kfold.md; a .json beside it)");
  CLI::Option* jobs_opt = cmd->add_option("--jobs", a->jobs, "runs at once (default 1)")->check(CLI::Range(1, 16));
  CLI::Option* threads_opt =
      cmd->add_option("--threads", a->threads, "learner threads of each run whose config leaves them on auto "
                                               "(default: cores / jobs)")
          ->check(CLI::Range(1, 256));
  CLI::Option* domain_opt = cmd->add_option("--domain-base", a->domain_base, "DDS domain of the first run (one each)")
                                ->capture_default_str()
                                ->check(CLI::Range(0, 230));
  CLI::Option* max_opt = cmd->add_option("--max-updates", a->max_updates, "cap every run's updates (smoke tests)")
                             ->check(CLI::PositiveNumber);
  CLI::Option* report_only = cmd->add_flag("--report-only", a->report_only, "write the table from what has finished");
  for (CLI::Option* o : {data_opt, jobs_opt, threads_opt, domain_opt, max_opt}) o->excludes(report_only);
  cmd->callback([a] {
    std::string command = "camrl kfold --config " + a->config + " --folds " + std::to_string(a->folds) + " --seeds " +
                          std::to_string(a->seeds) + (a->data.empty() ? "" : " --data " + a->data);
    if (a->max_updates > 0) command += " --max-updates " + std::to_string(a->max_updates);
    Status s = Kfold(*a, command);
    if (s.code() == StatusCode::kCancelled) {
      std::fprintf(stderr, "camrl kfold: %s\n", s.message().c_str());
      throw ExitRequest{130};
    }
    ExitOnError("kfold", s);
  });
}

}  // namespace camrl::cli
