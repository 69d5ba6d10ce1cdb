// camrl: one executable, one subcommand per job. See `camrl --help`.
#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "common/cli/commands.h"
#include "common/cpu/cpu_isa.h"

namespace {

// CLI11 answers `camrl frobnicate` with "A subcommand is required", which hides the typo.
// Walks the leading words of argv down the subcommand tree and names the first one that is
// not a command where a command is required. Returns the exit code, or -1 if all is well.
int RejectUnknownCommand(const CLI::App& app, int argc, char** argv) {
  const CLI::App* level = &app;
  std::string path = "camrl";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return -1;
    const auto subs = level->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty()) return -1;  // a leaf: the rest are its own arguments
    const CLI::App* next = nullptr;
    for (const CLI::App* sub : subs) {
      if (sub->check_name(word)) {
        next = sub;
        break;
      }
    }
    if (next == nullptr) {
      std::string names;
      for (const CLI::App* sub : subs) {
        if (!sub->get_group().empty()) names += (names.empty() ? "" : ", ") + sub->get_name();  // "" = hidden
      }
      std::fprintf(stderr, "%s: unknown command '%s' (commands: %s); see %s --help\n", path.c_str(),
                   word.c_str(), names.c_str(), path.c_str());
      return 2;
    }
    level = next;
    path += " " + word;
  }
  return -1;
}

}  // namespace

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
  // What this build can do beside its version: a container image is built without video
  // files, and the kernels' instruction set is chosen at start-up from the CPU.
  app.set_version_flag("--version", [] {
    const char* kernels = camrl::cpu::CheckIsaEnvironment() == nullptr
                              ? camrl::cpu::IsaName(camrl::cpu::ActiveIsa())
                              : "none: CAMRL_ISA is not usable here";
    return std::string("camrl 0.1.0 (video files: ") + (CAMRL_VIDEO ? "yes" : "no") +
           "; kernels: " + kernels + ")";
  });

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
  camrl::cli::AddClipsCommand(app);
  camrl::cli::AddExportCommand(app);
  camrl::cli::AddMonitorCommand(app);
  camrl::cli::AddAccountingCommand(app);
  camrl::cli::AddReproduceCommand(app);
  camrl::cli::AddKfoldCommand(app);
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print measured figures");
  bench->require_subcommand(1);
  camrl::cli::AddBenchEnvCommand(*bench);
  camrl::cli::AddBenchNnCommand(*bench);
  camrl::cli::AddBenchTransportCommand(*bench);

  if (const int code = RejectUnknownCommand(app, argc, argv); code >= 0) return code;
  // A CAMRL_ISA this CPU cannot run (or a misspelt one) stops every command up front, with
  // the reason, instead of an abort at the first kernel; help and version still answer.
  bool help = false;
  for (int i = 1; i < argc; ++i)
    help = help || !std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h") ||
           !std::strcmp(argv[i], "--version");
  if (const char* error = camrl::cpu::CheckIsaEnvironment(); error != nullptr && !help) {
    std::fprintf(stderr, "camrl: %s\n", error);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const camrl::cli::ExitRequest& e) {
    return e.code;
  }
  return 0;
}
