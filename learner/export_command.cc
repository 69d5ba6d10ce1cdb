// `camrl export`: a trained agent (a learner checkpoint) as an ONNX model file.
#include <cstdio>
#include <memory>
#include <string>

#include "common/cli/commands.h"
#include "learner/onnx_export.h"

namespace camrl::cli {
namespace {

struct ExportArgs {
  std::string checkpoint;
  std::string out;
  std::string network;
};

Status RunExport(const ExportArgs& a) {
  CAMRL_ASSIGN_OR_RETURN(learner::ExportSummary s,
                         learner::ExportCheckpointToOnnx(a.checkpoint, a.network, a.out));
  std::printf("export: %s network '%s' of %s (%s, env %s) -> %s (%zu bytes, ONNX opset %lld)\n",
              s.algorithm.c_str(), s.role.c_str(), a.checkpoint.c_str(), s.signature.c_str(),
              env::EnvKindName(s.kind), a.out.c_str(), s.bytes,
              static_cast<long long>(onnx_model::kOpsetVersion));
  std::printf("export: input 'frames' float32 [N,64,64,3] (BGR, 0..255, NHWC); output '%s' [N,%s]\n",
              s.output.c_str(), s.output == onnx_model::kQValuesOutput ? "actions" : "3");
  for (const auto& [k, v] : s.metadata) std::printf("  %s: %s\n", k.c_str(), v.c_str());
  std::fflush(stdout);
  return Status::Ok();
}

}  // namespace

void AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a trained agent (dqn or ddpg learner checkpoint) as an ONNX model: the greedy policy, "
                "preprocessing included, for OpenCV DNN or ONNX Runtime");
  cmd->footer(
      "The model takes 'frames', float32 [N,64,64,3]: the uint8 BGR HWC frames as 0..255 values (NHWC);\n"
      "the graph subtracts the mean and transposes itself. It returns 'q_values' [N,actions] (DQN, dueling\n"
      "included; act = argmax) or 'action' [N,3] in [-1,1] (DDPG actor). Batch norm is folded into the\n"
      "convolutions (running statistics). metadata_props carry env, action names, algorithm, network\n"
      "signature, camrl version and the checkpoint's evaluation figures. Run it with\n"
      "`camrl eval --agent onnx --model FILE` (OpenCV DNN); docs/DEPLOY.md shows ONNX Runtime.");
  cmd->add_option("--checkpoint", args->checkpoint, "a run's best.ckpt or ckpt-<step>.pb (algorithm ddqn or ddpg)")
      ->required();
  cmd->add_option("--out", args->out, "the .onnx file to write")->required();
  cmd->add_option("--network", args->network,
                  "which network of the checkpoint: online | target | ema (default: the one it names, "
                  "i.e. the one model selection evaluated)");
  cmd->callback([args] { ExitOnError("export", RunExport(*args)); });
}

}  // namespace camrl::cli
