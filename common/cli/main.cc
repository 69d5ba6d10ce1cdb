// camrl: one executable, one subcommand per job. See `camrl --help`.
#include <malloc.h>

#include <cstdio>

#include "common/cli/commands.h"

int main(int argc, char** argv) {
  // Every role moves 100-300 KB messages (trajectory chunks, sample batches, weights). With
  // glibc's defaults each such buffer is fresh mmap'd or trimmed-and-regrown heap, and page
  // faults were the largest cost of chunk ingest (perf). Keep freed memory for reuse.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  CLI::App app{
      "camrl: deep RL for frontal close-up shooting with a camera drone\n"
      "(Passalis & Tefas 2019) on a distributed actor-learner system over DDS."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "camrl 0.1.0");

  camrl::cli::AddRunCommand(app);
  camrl::cli::AddReplayCommand(app);
  camrl::cli::AddLearnerCommand(app);
  camrl::cli::AddActorCommand(app);
  camrl::cli::AddEvalCommand(app);
  camrl::cli::AddTrainPoseCommand(app);
  camrl::cli::AddDatasetCommand(app);
  camrl::cli::AddPlotCommand(app);
  camrl::cli::AddRenderCommand(app);
  camrl::cli::AddControlCommand(app);
  camrl::cli::AddMonitorCommand(app);
  camrl::cli::AddReproduceCommand(app);
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print measured figures");
  bench->require_subcommand(1);
  camrl::cli::AddBenchEnvCommand(*bench);
  camrl::cli::AddBenchNnCommand(*bench);
  camrl::cli::AddBenchTransportCommand(*bench);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const camrl::cli::ExitRequest& e) {
    return e.code;
  }
  return 0;
}
