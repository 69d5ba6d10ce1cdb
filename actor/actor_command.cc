// `camrl actor`: one actor process: the actor loop (actor.h) over DDS (dds_ports.h). Started
// by `camrl run`, or by hand.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <fstream>
#include <sstream>
#include <string>


#include "actor/actor.h"
#include "actor/dds_ports.h"
#include "common/cli/commands.h"
#include "common/cli/experiment_flags.h"
#include "common/config/config.h"
#include "common/data/dataset.h"
#include "common/env/env_config.h"
#include "common/env/env_data.h"
#include "common/transport/participant.h"

namespace camrl::cli {
namespace {

struct ActorFlags {
  ExperimentFlags experiment;  // --config --domain --experiment --data
  std::uint32_t id = 0;
  int num_envs = 0;
  int actors = 0;
  bool quiet = false;
  std::string ledger;
};

Status RunActorCommand(const ActorFlags& f) {
  // Overrides first, then Validate: a config without data.dir is fine with --data.
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, LoadConfigWithOverrides(f.experiment));
  CAMRL_RETURN_IF_ERROR(config::Validate(config).WithContext(f.experiment.config));
  if (config.data().dir().empty()) {
    return InvalidArgumentError(f.experiment.config + ": data.dir is empty: pass --data DIR (camrl run "
                                "generates synthetic data and passes it)");
  }
  CAMRL_ASSIGN_OR_RETURN(actor::ActorOptions options,
                         actor::ActorOptionsFromConfig(config, f.id, f.actors, f.num_envs));
  options.quiet = f.quiet;
  options.ledger_path = f.ledger;

  CAMRL_ASSIGN_OR_RETURN(env::EnvDataOptions eo, env::EnvDataOptionsFromConfig(config));
  CAMRL_ASSIGN_OR_RETURN(data::Dataset train, data::LoadHpid(config.data().dir(), config::TrainPersons(config),
                                                             env::LoadOptionsFor(eo)));
  CAMRL_ASSIGN_OR_RETURN(std::shared_ptr<const env::EnvData> env_data, env::PrepareEnvData(train, eo));
  train = data::Dataset();  // the env data holds what the simulator needs

  CAMRL_ASSIGN_OR_RETURN(transport::Participant participant,
                         transport::Participant::Create(config.domain_id(), config.name()));
  if (!f.quiet) {
    std::printf("actor %u: %s on persons %s (%d subjects), %d env copies, domain %u, experiment %s\n",
                f.id, config.env().kind().c_str(),
                data::FormatPersonList(env_data->persons).c_str(),
                static_cast<int>(env_data->subjects.size()), options.num_envs,
                config.domain_id(), config.name().c_str());
    std::fflush(stdout);
  }
  const std::atomic<bool>* stop = InstallStopSignalHandlers();
  CAMRL_ASSIGN_OR_RETURN(const std::uint64_t architecture, actor::ArchitectureHash(options));
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<actor::DdsActorPorts> ports,
                         actor::DdsActorPorts::Create(participant, options.id, architecture));
  actor::ActorSummary summary;
  return actor::RunActor(options, env_data, ports->ports(), stop, &summary);
}

}  // namespace

void AddActorCommand(CLI::App& app) {
  auto flags = std::make_shared<ActorFlags>();
  CLI::App* cmd = app.add_subcommand(
      "actor", "An actor process: steps environment copies with the newest weights and "
               "publishes trajectory chunks to the replay");
  AddExperimentFlags(cmd, &flags->experiment, /*with_data=*/true);
  cmd->add_option("--id", flags->id, "This actor's index 0..N-1 (env seed actor.seed + 1000 * id)")
      ->required();
  cmd->add_option("--num-envs", flags->num_envs, "Environment copies (overrides actor.num_envs)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--actors", flags->actors,
                  "Number of actors of the experiment (overrides run.actors; Ape-X epsilons and "
                  "the global-step fallback)")->check(CLI::Range(1, 1024));
  cmd->add_flag("--quiet", flags->quiet, "No progress lines");
  cmd->add_option("--ledger", flags->ledger,
                  "File counting the chunks this actor id published, one slot per start (survives "
                  "SIGKILL; `camrl run` reads it for the chunk accounting)");
  cmd->callback([flags] { ExitOnError("actor", RunActorCommand(*flags)); });
}

}  // namespace camrl::cli
