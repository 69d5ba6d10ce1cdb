// The subcommands of `camrl`. Each component owns the registration of its own commands;
// main.cc only calls these. A command's callback turns a Status into a one-line error
// message and a non-zero exit code through cli::Exit.
#ifndef CAMRL_COMMON_CLI_COMMANDS_H_
#define CAMRL_COMMON_CLI_COMMANDS_H_

#include <CLI/CLI.hpp>

#include "common/status.h"

namespace camrl::cli {

// Thrown from a command callback to end the program with `code` (0 = success). main
// catches it; this is the one place the CLI uses an exception, because CLI11 callbacks
// cannot return a value.
struct ExitRequest {
  int code;
};

// Prints "camrl <command>: <status message>" to stderr and requests exit code 1 when
// `status` is not OK; does nothing when it is.
void ExitOnError(const std::string& command, const Status& status);

void AddDatasetCommand(CLI::App& app);         // common/data: dataset synth|sheet
void AddEvalCommand(CLI::App& app);            // common/env: eval
void AddBenchEnvCommand(CLI::App& bench);      // common/env: bench env
void AddBenchNnCommand(CLI::App& bench);       // common/nn: bench nn
void AddBenchTransportCommand(CLI::App& bench);// common/transport: bench transport
void AddReplayCommand(CLI::App& app);          // replay: replay
void AddLearnerCommand(CLI::App& app);         // learner: learner
void AddActorCommand(CLI::App& app);           // actor: actor
void AddTrainPoseCommand(CLI::App& app);     // learner: train-pose
void AddRunCommand(CLI::App& app);             // deploy-side orchestrator: run
void AddAccountingCommand(CLI::App& app);      // deploy-side: accounting (run's chunk accounting, from files)
void AddPlotCommand(CLI::App& app);            // common/tb: plot
void AddRenderCommand(CLI::App& app);          // tools/render: render
void AddControlCommand(CLI::App& app);         // tools/render: control
void AddClipsCommand(CLI::App& app);           // tools/render: clips
void AddMonitorCommand(CLI::App& app);         // tools/monitor: monitor
void AddReproduceCommand(CLI::App& app);       // tools/report: reproduce
void AddKfoldCommand(CLI::App& app);           // tools/report: kfold
void AddExportCommand(CLI::App& app);          // learner: export (ONNX)

}  // namespace camrl::cli

#endif  // CAMRL_COMMON_CLI_COMMANDS_H_
