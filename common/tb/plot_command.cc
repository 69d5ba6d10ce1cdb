// camrl plot RUN_DIR --out FILE.png
#include <memory>
#include <string>

#include "common/cli/commands.h"
#include "common/tb/plot.h"

namespace camrl::cli {
namespace {

struct PlotArgs {
  std::string run_dir;
  std::string out;
};

Status RunPlot(const PlotArgs& a) {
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
              "RUN_DIR/metrics.csv as a PNG");
  cmd->add_option("run_dir", args->run_dir, "run directory holding metrics.csv")->required();
  cmd->add_option("--out", args->out, "output PNG file")->required();
  cmd->callback([args] { ExitOnError("plot", RunPlot(*args)); });
}

}  // namespace camrl::cli
