// `camrl learner`: the learner service (learner_service.h) over DDS (dds_link.h).
#include <csignal>
#include <cstdio>

#include "common/cli/commands.h"
#include "common/cli/experiment_flags.h"
#include "common/config/config.h"
#include "common/nn/thread_pool.h"
#include "learner/dds_link.h"
#include "learner/learner_core.h"
#include "learner/learner_service.h"
#include "learner/splits.h"

namespace camrl::cli {
namespace {

struct LearnerArgs {
  ExperimentFlags experiment;  // --config --domain --experiment --data
  std::string run_dir;
  long long total_updates = -1;
  bool quiet = false;
};

Status RunLearner(const LearnerArgs& args) {
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, LoadConfigWithOverrides(args.experiment));
  if (args.total_updates >= 0) {
    config.mutable_learner()->set_total_updates(static_cast<std::uint64_t>(args.total_updates));
  }
  std::string run_dir = !args.run_dir.empty() ? args.run_dir : config.learner().run_dir();
  if (run_dir.empty()) run_dir = "runs/" + config.name();
  config.mutable_learner()->set_run_dir(run_dir);
  if (config.data().dir().empty() && config.data().synthetic()) {
    config.mutable_data()->set_dir(run_dir + "/data");  // where `camrl run` generates it
  }
  Status valid = config::Validate(config);
  if (!valid.ok()) return valid.WithContext(args.experiment.config + " (with command-line overrides)");

  // The service checkpoints and exits cleanly when this is set.
  const std::atomic<bool>* interrupted = InstallStopSignalHandlers();
  if (!args.quiet) {
    const int threads = learner::LearnerThreads(config, nn::AvailableCores());
    std::printf("learner: %s %s on %s, experiment '%s' domain %u, run directory %s, %d thread%s%s\n",
                config.learner().algorithm().c_str(), config.env().reward().c_str(),
                config.env().kind().c_str(), config.name().c_str(), config.domain_id(),
                run_dir.c_str(), threads, threads == 1 ? "" : "s",
                config.learner().threads() == 0 ? " (learner.threads auto)" : "");
    std::fflush(stdout);
  }
  CAMRL_ASSIGN_OR_RETURN(learner::Splits splits, learner::LoadSplits(config, config.data().dir()));
  if (!args.quiet) {
    std::printf("learner: train persons %s: %zu subjects from %s\n", splits.train_persons.c_str(),
                splits.train->subjects.size(), config.data().dir().c_str());
  }
  if (splits.val != nullptr && !args.quiet) {
    std::printf("learner: validation persons %s: %zu subjects (model selection; the actors never see them)\n",
                splits.val_persons.c_str(), splits.val->subjects.size());
  }
  if (splits.test == nullptr) {
    std::fprintf(stderr, "camrl learner: note: test split skipped: %s\n", splits.test_note.c_str());
  } else if (!args.quiet) {
    std::printf("learner: test persons %s: %zu subjects (final table only)\n",
                splits.test_persons.c_str(), splits.test->subjects.size());
  }

  CAMRL_ASSIGN_OR_RETURN(transport::Participant participant,
                         transport::Participant::Create(config.domain_id(), config.name()));
  transport::SampleClientOptions sample;
  sample.learner_id = config.learner().id();
  sample.batch_size = config.learner().batch();
  sample.in_flight = static_cast<int>(std::max<std::uint32_t>(1, config.learner().requests_in_flight()));
  // In lockstep the replay answers a request only after the actor's next step, so a slow
  // warm-up may hold the first one past resend_after; the replay skips the resend of a
  // request it has answered, so it costs no second batch of the limiter's budget.
  sample.expected_action_dim = config::ActionDim(config);
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<learner::DdsBatchSource> source,
                         learner::DdsBatchSource::Create(participant, sample));
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<learner::DdsServiceLink> link,
                         learner::DdsServiceLink::Create(participant, config.learner().id()));

  learner::ServiceOptions options;
  options.run_dir = run_dir;
  options.quiet = args.quiet;
  options.interrupted = interrupted;
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<learner::LearnerService> service,
                         learner::LearnerService::Create(config, std::move(splits), options));
  CAMRL_ASSIGN_OR_RETURN(learner::RunOutcome outcome, service->Run(source.get(), link.get()));
  (void)outcome;
  return Status::Ok();
}

}  // namespace

void AddLearnerCommand(CLI::App& app) {
  auto args = std::make_shared<LearnerArgs>();
  CLI::App* cmd = app.add_subcommand(
      "learner",
      "The learner service: trains DDQN/DDPG on batches from `camrl replay`, broadcasts weights,\n"
      "evaluates on the train split, keeps best.ckpt and writes the run directory");
  AddExperimentFlags(cmd, &args->experiment, /*with_data=*/true);
  cmd->add_option("--run-dir", args->run_dir,
                  "Run directory (overrides learner.run_dir; default runs/<name>)");
  cmd->add_option("--total-updates", args->total_updates,
                  "Updates to train (overrides learner.total_updates)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", args->quiet, "No progress lines on stdout");
  cmd->callback([args] { ExitOnError("learner", RunLearner(*args)); });
}

}  // namespace camrl::cli
