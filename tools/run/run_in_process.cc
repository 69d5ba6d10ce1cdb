#include "tools/run/run_in_process.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "actor/actor.h"
#include "actor/inproc_ports.h"
#include "common/cli/progress.h"
#include "tools/run/run_orchestrator.h"
#include "tools/run/run_progress.h"
#include "tools/run/run_services_log.h"
#include "common/config/config.h"
#include "common/transport/inproc_hub.h"
#include "learner/inproc_link.h"
#include "learner/learner_service.h"
#include "learner/splits.h"
#include "replay/inproc_ports.h"
#include "replay/replay_server.h"

namespace camrl::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The first failure of any role, with the role's name; later ones are dropped.
class FirstFailure {
 public:
  void Record(const std::string& role, const Status& s) {
    if (s.ok()) return;
    std::lock_guard<std::mutex> lock(mu_);
    if (status_.ok()) status_ = s.WithContext(role);
  }
  Status Get() const {
    std::lock_guard<std::mutex> lock(mu_);
    return status_;
  }

 private:
  mutable std::mutex mu_;
  Status status_;  // guarded by mu_
};

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

}  // namespace

Status RunInProcess(const RunPlan& plan, const std::atomic<int>* signal_number) {
  const ExperimentConfig& config = plan.config;
  const RunConfig& rc = config.run();
  std::error_code ec;
  fs::create_directories(fs::path(plan.run_dir) / "logs", ec);
  if (ec) return InternalError(plan.run_dir + "/logs: cannot create: " + ec.message());
  fs::create_directories(AccountingDir(plan), ec);
  if (ec) return InternalError(AccountingDir(plan) + ": cannot create: " + ec.message());
  CAMRL_RETURN_IF_ERROR(WriteChildConfig(plan));

  // Everything that can fail on bad input, before any thread starts. The actors share the
  // learner's train split: the same persons, loaded the same way as `camrl actor` does.
  CAMRL_ASSIGN_OR_RETURN(learner::Splits splits, learner::LoadSplits(config, plan.data_dir));
  if (splits.test == nullptr) std::fprintf(stderr, "camrl run: note: test split skipped: %s\n", splits.test_note.c_str());
  std::shared_ptr<const env::EnvData> train = splits.train;
  std::vector<actor::ActorOptions> actor_options;
  for (int i = 0; i < plan.actors; ++i) {
    CAMRL_ASSIGN_OR_RETURN(actor::ActorOptions o,
                           actor::ActorOptionsFromConfig(config, static_cast<std::uint32_t>(i), plan.actors, 0));
    o.quiet = true;
    o.ledger_path = (fs::path(AccountingDir(plan)) / ("actor-" + std::to_string(i) + ".ledger")).string();
    actor_options.push_back(std::move(o));
  }
  CAMRL_ASSIGN_OR_RETURN(const std::uint64_t architecture, actor::ArchitectureHash(actor_options[0]));

  const std::string learner_log = LogPath(plan, "learner");
  std::unique_ptr<std::FILE, FileCloser> log(std::fopen(learner_log.c_str(), "w"));
  if (log == nullptr) return InternalError(learner_log + ": cannot open: " + std::strerror(errno));
  std::atomic<bool> interrupted{false};  // set on a signal: every role stops, the learner checkpoints
  learner::ServiceOptions lo;
  lo.run_dir = plan.run_dir;
  lo.out = log.get();
  lo.err = log.get();  // as a child's stderr goes to its log
  lo.interrupted = &interrupted;
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<learner::LearnerService> learner,
                         learner::LearnerService::Create(config, std::move(splits), lo));

  std::unique_ptr<ServicesLog> services;
  if (rc.services_log_every_s() > 0) {
    StatusOr<std::unique_ptr<ServicesLog>> s = ServicesLog::Open(plan.run_dir);
    if (s.ok()) {
      services = std::move(*s);
    } else {  // monitoring must not stop the run
      std::fprintf(stderr, "camrl run: no services record: %s\n", s.status().ToString().c_str());
    }
  }

  transport::InprocHub hub;
  replay::InprocReplayPorts replay_ports(&hub);  // outlives the server
  replay::ReplayServerOptions ro;
  ro.accounting_path = (fs::path(AccountingDir(plan)) / "replay.json").string();
  ro.status_every = milliseconds(0);
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<replay::ReplayServer> replay,
                         replay::ReplayServer::Create(config, ro, replay_ports.ports()));

  std::printf("camrl run: experiment '%s' in this process: replay, learner, %d actor(s) as threads; "
              "the learner's log is %s\n",
              config.name().c_str(), plan.actors, learner_log.c_str());
  std::printf("camrl run: TensorBoard files and metrics.csv in %s (`camrl plot %s --out curves.png`)\n",
              plan.run_dir.c_str(), plan.run_dir.c_str());
  std::fflush(stdout);

  const auto start = Clock::now();
  FirstFailure failure;
  std::atomic<bool> learner_done{false};
  std::vector<std::thread> threads;
  threads.emplace_back([&] { failure.Record("replay", replay->Run(&interrupted)); });
  for (int i = 0; i < plan.actors; ++i) {
    threads.emplace_back([&, i] {
      const actor::ActorOptions& o = actor_options[static_cast<std::size_t>(i)];
      Status s;
      {
        actor::InprocActorPorts ports(&hub, o.id, architecture);
        actor::ActorSummary summary;
        s = actor::RunActor(o, train, ports.ports(), &interrupted, &summary);
      }
      failure.Record("actor-" + std::to_string(i), s);
      if (!s.ok()) hub.RequestStop("actor " + std::to_string(i) + " failed: " + s.message());
    });
  }
  learner::InprocBatchSource source(&hub, config.learner().id(), config.learner().batch(),
                                    static_cast<int>(config.learner().requests_in_flight()),
                                    config::ActionDim(config));
  learner::InprocServiceLink link(&hub, config.learner().id());
  threads.emplace_back([&] {
    StatusOr<learner::RunOutcome> r = learner->Run(&source, &link);
    failure.Record("learner", r.status());
    // Finished runs have asked already; a failed or interrupted learner stops the rest here.
    hub.RequestStop(r.ok() ? "the learner stopped" : "the learner failed: " + r.status().message());
    learner_done = true;
  });

  ProgressLine line;
  const double total = static_cast<double>(config.learner().total_updates());
  const double period = std::max(0.1, static_cast<double>(rc.progress_every_s()));
  auto last_progress = Clock::now(), last_services = Clock::now();
  int signal_seen = 0;
  while (!learner_done.load()) {
    if (const int sig = signal_number->load(); sig != 0 && signal_seen == 0) {
      signal_seen = sig;
      line.Break();
      std::printf("camrl run: %s received: stopping every role\n", strsignal(sig));
      std::fflush(stdout);
      interrupted = true;
      hub.RequestStop(std::string("camrl run got ") + strsignal(sig));
    }
    if (Since(last_progress) >= period) {
      last_progress = Clock::now();
      line.Draw(FormatProgress(SummarizeStats(hub.LatestStats(), Since(start), total)));
    }
    if (services && Since(last_services) >= rc.services_log_every_s()) {
      last_services = Clock::now();
      services->Record(hub.LatestStats(), Since(start));
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
  for (std::thread& t : threads) t.join();
  hub.Close();
  line.Draw(FormatProgress(SummarizeStats(hub.LatestStats(), Since(start), total)));
  line.Break();
  if (services) services->Record(hub.LatestStats(), Since(start));
  ReportRunAccounting(plan);
  if (signal_seen != 0) return CancelledError(std::string("stopped by ") + strsignal(signal_seen));
  CAMRL_RETURN_IF_ERROR(failure.Get());
  return PrintEvaluation(plan, Since(start));
}

}  // namespace camrl::cli
