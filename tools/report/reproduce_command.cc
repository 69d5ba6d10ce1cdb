// camrl reproduce TARGET --data DIR: the paper's tables through the real system.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "common/cli/commands.h"
#include "tools/run/run_process.h"
#include "common/config/config.h"
#include "common/nn/thread_pool.h"
#include "tools/report/catalog.h"
#include "tools/report/figures.h"
#include "tools/report/report.h"
#include "tools/report/runner.h"

namespace camrl::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_signal{0};
extern "C" void OnReproduceSignal(int sig) { g_signal.store(sig); }

struct ReproduceArgs {
  std::string target;
  std::string data;
  std::string out = "results";
  std::string runs = "runs/reproduce";
  report::CatalogOptions catalog;  // --configs and the seeds of each table, with their defaults
  int jobs = 0;
  int threads = 0;
  int domain_base = 100;
  long long max_updates = 0;
  int pose_epochs = 100;
  std::string only;
  bool report_only = false;
  bool list = false;
};

// --only "a,b": experiments whose id contains one of the comma-separated parts.
bool Selected(const std::string& only, const std::string& id) {
  if (only.empty()) return true;
  std::size_t start = 0;
  while (start <= only.size()) {
    const std::size_t comma = std::min(only.find(',', start), only.size());
    const std::string part = only.substr(start, comma - start);
    if (!part.empty() && id.find(part) != std::string::npos) return true;
    start = comma + 1;
  }
  return false;
}

Status Reproduce(const ReproduceArgs& a, const std::string& command) {
  CAMRL_ASSIGN_OR_RETURN(std::vector<report::Table> tables, report::Catalog(a.target, a.catalog));
  std::vector<const report::Experiment*> experiments;
  std::set<std::string> seen;
  for (const report::Table& t : tables) {
    for (const report::Row& r : t.rows) {
      for (const report::Experiment& e : r.runs) {
        if (!Selected(a.only, e.id)) continue;
        if (seen.insert(e.id).second) experiments.push_back(&e);
      }
    }
  }
  if (experiments.empty()) return InvalidArgumentError("--only '" + a.only + "' selects no experiment (see --list)");
  if (a.list) {
    for (const report::Experiment* e : experiments) {
      std::printf("%-28s %s%s (%llu updates)\n", e->id.c_str(), e->base.c_str(),
                  e->patch.empty() ? "" : (" + " + e->patch).c_str(),
                  static_cast<unsigned long long>(e->config.learner().total_updates()));
    }
    std::printf("%zu experiments\n", experiments.size());
    return Status::Ok();
  }
  if (a.data.empty()) {
    return InvalidArgumentError("--data DIR is required: the real Head Pose Image Database directory or a synthetic set made "
                                "by `camrl dataset synth --out DIR`");
  }
  if (!fs::is_directory(a.data)) {
    return NotFoundError("--data " + a.data + ": no such directory (make one with `camrl dataset synth --out " +
                         a.data + "`)");
  }
  report::RunnerOptions ro;
  CAMRL_ASSIGN_OR_RETURN(ro.exe, SelfExecutable());
  ro.data_dir = fs::absolute(a.data).lexically_normal().string();
  ro.runs_dir = a.runs;
  ro.archive_dir = (fs::path(a.out) / "runs").string();
  const int cores = nn::AvailableCores();
  // One single-threaded experiment per core finishes a table sooner than fewer experiments
  // with more learner threads each: two 5,000-update DCS runs took 60 s as 2 jobs x 1 thread
  // and 72 s as 1 job x 2 threads on 2 cores, since a threaded learner loses time whenever
  // its actor or replay takes one of its cores.
  ro.jobs = a.jobs > 0 ? a.jobs : std::min(16, cores);
  ro.learner_threads = a.threads > 0 ? a.threads : std::max(1, cores / ro.jobs);
  ro.domain_base = a.domain_base;
  ro.max_updates = a.max_updates;
  ro.stop = &g_signal;
  std::signal(SIGINT, OnReproduceSignal);
  std::signal(SIGTERM, OnReproduceSignal);

  const ExperimentConfig& first = experiments.front()->config;
  report::ReportContext ctx;
  ctx.data_dir = a.data;
  ctx.train_persons = report::PersonsLabel(config::TrainPersons(first));
  ctx.test_persons = report::PersonsLabel(config::TestPersons(first));
  ctx.test_present = report::PersonsPresent(a.data, config::TestPersons(first));
  ctx.command = command;
  ctx.pose_epochs = a.pose_epochs;
  ctx.max_updates = a.max_updates;
  if (!report::PersonsPresent(a.data, config::TrainPersons(first))) {
    return NotFoundError("--data " + a.data + " lacks some of the train persons " + ctx.train_persons +
                         " (PersonNN directories)");
  }
  std::printf("reproduce %s: %zu experiments, data %s (test persons %s: %s), runs in %s, results in %s\n",
              a.target.c_str(), experiments.size(), a.data.c_str(), ctx.test_persons.c_str(),
              ctx.test_present ? "present" : "absent", a.runs.c_str(), a.out.c_str());
  std::fflush(stdout);
  Status run_status = Status::Ok();
  if (!a.report_only) run_status = report::RunExperiments(experiments, ro);
  if (run_status.code() == StatusCode::kCancelled) return run_status;
  CAMRL_RETURN_IF_ERROR(run_status);

  std::map<std::string, report::Result> results;
  CAMRL_RETURN_IF_ERROR(report::RunBaselines(tables, ro, ctx, !a.report_only, &results));
  // Every row of the tables, not only what --only selected: what finished earlier shows.
  for (const report::Table& t : tables) {
    for (const report::Row& r : t.rows) {
      for (const report::Experiment& e : r.runs) {
        if (results.count(e.id) != 0) continue;
        // A stale result (the catalog's config changed since) shows as not run yet.
        const std::string dir = report::CurrentResultDir(ro, e);
        if (dir.empty()) {
          results[e.id] = report::Result{};
          continue;
        }
        CAMRL_ASSIGN_OR_RETURN(results[e.id], report::ReadRunResult(dir));
      }
    }
  }
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) return InternalError(a.out + ": cannot create: " + ec.message());
  for (const report::Table& t : tables) {
    std::string md = report::TableMarkdown(t, results, ctx);
    CAMRL_ASSIGN_OR_RETURN(std::string figs,
                           report::WriteFigures(t, ro, (fs::path(a.out) / "figures").string(), "figures/"));
    if (!figs.empty()) md += "\n## Figures\n\n" + figs;
    const fs::path path = fs::path(a.out) / (t.target + ".md");
    std::ofstream f(path, std::ios::trunc);
    f << md;
    if (!f) return InternalError(path.string() + ": cannot write");
    std::printf("reproduce: wrote %s\n", path.string().c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Run the experiments of the paper's tables through the real system (replay, learner, actors), "
      "resumably, and write results/TARGET.md with the paper's rows beside camrl's, plus figures");
  cmd->add_option("target", a->target, "table2 | table3 | table4 | table5 | table6 | all")
      ->required()
      ->check(CLI::IsMember(report::Targets()));
  CLI::Option* data_opt = cmd->add_option("--data", a->data, "HPID-layout data directory (real, or `camrl dataset synth` output)");
  CLI::Option* out_opt = cmd->add_option("--out", a->out, "where the tables and figures go")->capture_default_str();
  CLI::Option* runs_opt = cmd->add_option("--runs", a->runs, "one run directory per experiment (resume state lives here)")
      ->capture_default_str();
  cmd->add_option("--configs", a->catalog.configs_dir, "the base experiment configs")->capture_default_str();
  CLI::Option* jobs_opt = cmd->add_option("--jobs", a->jobs, "experiments at once (default: cores, each learner on one thread)")->check(CLI::Range(1, 16));
  CLI::Option* threads_opt = cmd->add_option("--threads", a->threads,
                  "learner threads of each experiment whose config leaves learner.threads on auto "
                  "(default: cores / jobs)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--seeds", a->catalog.seeds, "seeds of the hint rows")->capture_default_str()->check(CLI::Range(1, 10));
  cmd->add_option("--table2-seeds", a->catalog.table2_seeds, "seeds of every Table 2 (e_thres) row")
      ->capture_default_str()
      ->check(CLI::Range(1, 10));
  cmd->add_option("--table3-seeds", a->catalog.table3_seeds, "seeds of every Table 3 (a_p, a_r) row")
      ->capture_default_str()
      ->check(CLI::Range(1, 10));
  cmd->add_option("--ddpg-code-runs", a->catalog.ddpg_code_repeats,
                  "runs of each seed of Table 5's authors'-code DDPG row (the same seed does not give "
                  "the same run; the row is the mean of all of them)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10));
  CLI::Option* domain_base_opt = cmd->add_option("--domain-base", a->domain_base, "DDS domain of the first experiment (one domain each)")
      ->capture_default_str()
      ->check(CLI::Range(0, 230));
  CLI::Option* max_updates_opt = cmd->add_option("--max-updates", a->max_updates, "cap every run's updates (smoke tests; not the paper's budget)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--only", a->only, "run only experiments whose id contains one of these comma-separated parts");
  CLI::Option* pose_epochs_opt = cmd->add_option("--pose-epochs", a->pose_epochs, "train-pose epochs of the pose-regression row")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  CLI::Option* report_only =
      cmd->add_flag("--report-only", a->report_only, "write the tables from what has finished; run nothing");
  CLI::Option* list = cmd->add_flag("--list", a->list, "print the experiments and exit");
  // What only running needs refuses --report-only and --list; what only a report needs
  // refuses --list, so no option given is silently left unused.
  for (CLI::Option* o : {jobs_opt, threads_opt, domain_base_opt}) o->excludes(report_only)->excludes(list);
  for (CLI::Option* o : {data_opt, out_opt, runs_opt, max_updates_opt, pose_epochs_opt, report_only}) o->excludes(list);
  cmd->callback([a, cmd] {
    std::string command = "deploy/reproduce.sh " + a->target + (a->data.empty() ? "" : " --data " + a->data);
    if (a->max_updates > 0) command += " --max-updates " + std::to_string(a->max_updates);
    if (a->pose_epochs != 100) command += " --pose-epochs " + std::to_string(a->pose_epochs);
    Status s = Reproduce(*a, command);
    if (s.code() == StatusCode::kCancelled) {
      std::fprintf(stderr, "camrl reproduce: %s\n", s.message().c_str());
      throw ExitRequest{130};
    }
    (void)cmd;
    ExitOnError("reproduce", s);
  });
}

}  // namespace camrl::cli
