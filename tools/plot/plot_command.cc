// camrl plot RUN_DIR --out FILE.png [--services [--keys role/key,...]]
#include <memory>
#include <string>
#include <vector>

#include "common/cli/commands.h"
#include "tools/plot/plot.h"

namespace camrl::cli {
namespace {

struct PlotArgs {
  std::string run_dir;
  std::string out;
  bool services = false;
  std::vector<std::string> keys;
};

Status RunServicesPlot(const PlotArgs& a) {
  const std::string path = a.run_dir + "/services.csv";
  StatusOr<tb::ServicesSeries> read = tb::ReadServicesCsv(path);
  if (read.status().code() == StatusCode::kNotFound) {
    return NotFoundError(path + ": not found; `camrl run` writes it (run.services_log_every_s > 0), "
                         "and so does `camrl monitor --record RUN_DIR`");
  }
  CAMRL_ASSIGN_OR_RETURN(tb::ServicesSeries s, std::move(read));
  const std::vector<std::string>& keys = a.keys.empty() ? tb::DefaultServiceKeys() : a.keys;
  CAMRL_RETURN_IF_ERROR(tb::WriteServicesPng(s, keys, a.run_dir + " (services)", a.out).WithContext(path));
  std::printf("plot: %zu keys of %zu services stats -> %s\n", keys.size(), s.by_key.size(), a.out.c_str());
  return Status::Ok();
}

Status RunPlot(const PlotArgs& a) {
  if (a.services) return RunServicesPlot(a);
  StatusOr<tb::MetricsSeries> read = tb::ReadMetricsCsv(a.run_dir + "/metrics.csv");
  if (read.status().code() == StatusCode::kNotFound) {
    return NotFoundError(a.run_dir + "/metrics.csv: not found; RUN_DIR must be a run directory written by "
                         "`camrl run` or `camrl learner` (e.g. runs/NAME)");
  }
  CAMRL_ASSIGN_OR_RETURN(tb::MetricsSeries s, std::move(read));
  CAMRL_RETURN_IF_ERROR(tb::WritePlotPng(s, a.run_dir, a.out));
  std::printf("plot: %zu rows (%zu evaluations) -> %s\n", s.update.size(), s.eval_update.size(),
              a.out.c_str());
  return Status::Ok();
}

}  // namespace

void AddPlotCommand(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "Draw a run's training curves (loss, mean Q, eval error a/b vs update) from "
              "RUN_DIR/metrics.csv as a PNG, or with --services its services' stats from "
              "RUN_DIR/services.csv");
  cmd->add_option("run_dir", args->run_dir, "run directory holding metrics.csv")->required();
  cmd->add_option("--out", args->out, "output PNG file")->required();
  CLI::Option* services = cmd->add_flag(
      "--services", args->services, "Draw RUN_DIR/services.csv instead: each service's stats over the learner's updates");
  cmd->add_option("--keys", args->keys,
                  "With --services: role/key panels, comma-separated (default "
                  "replay/chunks_staged,replay/size,actor/steps_per_s,learner/updates_per_s)")
      ->delimiter(',')
      ->needs(services);
  cmd->callback([args] { ExitOnError("plot", RunPlot(*args)); });
}

}  // namespace camrl::cli
