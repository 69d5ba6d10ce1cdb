// `camrl monitor`: a live terminal view of a running experiment, from its stats, flow and
// control topics (monitor_model.h says which figure comes from where).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "common/cli/commands.h"
#include "common/cli/experiment_flags.h"
#include "tools/run/run_services_log.h"
#include "common/config/config.h"
#include "tools/monitor/monitor_model.h"
#include "tools/monitor/monitor_terminal.h"
#include "common/transport/control_channel.h"
#include "common/transport/flow_channel.h"
#include "common/transport/participant.h"
#include "common/transport/stats_channel.h"

namespace camrl::cli {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct MonitorArgs {
  std::string experiment;
  std::string config;       // optional: name and domain_id from a config file
  int domain = -1;
  double refresh_s = 1.0;
  bool once = false;
  bool json = false;
  bool plain = false;
  bool exit_when_done = false;
  double settle_s = 2.5;
  double timeout_s = -1;    // -1: 10 with --once, else wait forever
  double stale_after_s = 5;
  std::string record_dir;   // non-empty: services.csv + TensorBoard there (run_services_log.h)
  double record_every_s = 10;
};

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string Render(const monitor::MonitorSnapshot& s, bool json) {
  return json ? monitor::FormatJson(s) + "\n" : monitor::FormatText(s);
}

Status NothingHeard(const std::string& experiment, std::uint32_t domain, double waited_s) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.0f", waited_s);
  return UnavailableError("nothing heard from experiment '" + experiment + "' on DDS domain " +
                          std::to_string(domain) + " within " + b +
                          " s: start it with `camrl run --config FILE`, or pass the run's --experiment NAME and "
                          "--domain D (or --config FILE)");
}

Status RunMonitor(const MonitorArgs& args) {
  std::string experiment = args.experiment;
  std::uint32_t domain = 0;
  if (!args.config.empty()) {
    CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, config::LoadConfigUnvalidated(args.config));
    if (experiment.empty()) experiment = config.name();
    domain = config.domain_id();
  }
  if (args.domain >= 0) domain = static_cast<std::uint32_t>(args.domain);
  if (experiment.empty()) {
    return InvalidArgumentError("which experiment? pass --experiment NAME (the run's name) or --config FILE");
  }
  if (args.refresh_s <= 0) return InvalidArgumentError("--refresh must be > 0 seconds");
  if (!args.record_dir.empty() && args.once) {
    return InvalidArgumentError("--record keeps a history: use it without --once");
  }
  std::unique_ptr<ServicesLog> record;
  if (!args.record_dir.empty()) {
    CAMRL_ASSIGN_OR_RETURN(record, ServicesLog::Open(args.record_dir));
  }
  const double timeout_s = args.timeout_s >= 0 ? args.timeout_s : (args.once ? 10.0 : 0.0);

  const std::atomic<bool>* stop = InstallStopSignalHandlers();
  CAMRL_ASSIGN_OR_RETURN(transport::Participant participant, transport::Participant::Create(domain, experiment));
  CAMRL_ASSIGN_OR_RETURN(auto stats, transport::StatsSubscriber::Create(participant));
  transport::FlowSubscriberOptions flow_options;
  flow_options.stale_after = milliseconds(static_cast<long>(args.stale_after_s * 1000));
  CAMRL_ASSIGN_OR_RETURN(auto flow, transport::FlowSubscriber::Create(participant, flow_options));
  CAMRL_ASSIGN_OR_RETURN(auto control, transport::ControlChannel::Create(participant));

  const auto start = Clock::now();
  monitor::MonitorModel model(experiment, domain, args.stale_after_s);
  auto observe = [&] {
    const double now = Seconds(start);
    model.Observe(stats->Latest(), now);
    if (auto f = flow->Latest()) model.SetFlow(f->accepting, f->staged_chunks, f->staging_capacity);
    model.SetStop(control->stop_requested(), control->stop_reason());
    return model.Snapshot(now);
  };

  if (args.once) {
    // Wait for every role, then one settle period so rates span more than one publication.
    double complete_at = -1;
    while (!stop->load()) {
      const monitor::MonitorSnapshot s = observe();
      const double t = Seconds(start);
      if (s.complete() && complete_at < 0) complete_at = t;
      if (complete_at >= 0 && t - complete_at >= args.settle_s) break;
      if (timeout_s > 0 && t >= timeout_s) {
        if (!s.anything_heard()) return NothingHeard(experiment, domain, timeout_s);
        break;  // partial: print what is there ("missing" names the rest)
      }
      std::this_thread::sleep_for(milliseconds(100));
    }
    const monitor::MonitorSnapshot s = observe();
    std::fputs(Render(s, args.json).c_str(), stdout);
    if (!args.json && !s.complete()) {
      std::string m;
      for (const std::string& r : s.missing()) m += (m.empty() ? "" : ", ") + r;
      std::fprintf(stderr, "camrl monitor: note: not heard from %s within %.0f s\n", m.c_str(), timeout_s);
    }
    return Status::Ok();
  }

  std::string over_note;
  {
    monitor::MonitorTerminal term(!args.plain && !args.json);
    auto next_draw = Clock::now();
    auto next_record = Clock::now();
    while (!stop->load()) {
      if (record && Clock::now() >= next_record) {
        record->Record(stats->Latest(), Seconds(start));
        next_record = Clock::now() + milliseconds(static_cast<long>(args.record_every_s * 1000));
      }
      // Observed every 100 ms, drawn every --refresh: the end of the experiment is seen at
      // once even when a recorder draws once a minute, and it is drawn when it comes.
      const monitor::MonitorSnapshot s = observe();
      const bool over = args.exit_when_done && s.experiment_over();
      if (over || Clock::now() >= next_draw) {
        std::string frame = Render(s, args.json);
        if (term.tty()) frame += "(q or Ctrl-C quits; refresh " + std::to_string(args.refresh_s).substr(0, 4) + " s)\n";
        term.Draw(frame);
        next_draw = Clock::now() + milliseconds(static_cast<long>(args.refresh_s * 1000));
      }
      if (!s.anything_heard() && timeout_s > 0 && Seconds(start) >= timeout_s) {
        return NothingHeard(experiment, domain, timeout_s);
      }
      if (over) {
        over_note = s.stop_requested ? "stop requested (" + s.stop_reason + ")"
                                     : "every process silent for " + std::to_string(int(args.stale_after_s)) + " s";
        break;
      }
      if (term.WaitForQuitKey(milliseconds(100))) break;
    }
  }  // terminal restored
  if (record) {
    record->Record(stats->Latest(), Seconds(start));
    std::printf("camrl monitor: %llu rows in %s\n", static_cast<unsigned long long>(record->rows()),
                record->csv_path().c_str());
  }
  if (!over_note.empty()) std::printf("camrl monitor: experiment '%s' is over: %s\n", experiment.c_str(), over_note.c_str());
  return Status::Ok();
}

}  // namespace

void AddMonitorCommand(CLI::App& app) {
  auto args = std::make_shared<MonitorArgs>();
  CLI::App* cmd = app.add_subcommand(
      "monitor",
      "Live view of a running experiment: per-actor steps/s, episode error, epsilon and weights lag; replay size and "
      "rate limiter; learner updates/s, loss and last evaluation. Refreshes in place on a terminal (q quits), plain "
      "blocks otherwise.");
  cmd->add_option("--experiment", args->experiment, "Experiment name (the run's --experiment / config name)");
  cmd->add_option("--config", args->config, "Take the experiment name and domain from this config")
      ->check(CLI::ExistingFile);
  cmd->add_option("--domain", args->domain, "DDS domain id (default: the config's, else 0)")->check(CLI::Range(0, 230));
  // Options that shape the live view refuse --once (one snapshot, no view), and the ones
  // that only qualify another need it, so nothing given is silently left unused.
  CLI::Option* refresh = cmd->add_option("--refresh", args->refresh_s, "Seconds between refreshes")->capture_default_str();
  CLI::Option* once =
      cmd->add_flag("--once", args->once, "Print one snapshot once every role was heard (plus --settle) and exit");
  CLI::Option* json = cmd->add_flag("--json", args->json, "One JSON line per snapshot instead of the text view");
  CLI::Option* plain = cmd->add_flag("--plain", args->plain, "Plain blocks even on a terminal (no cursor movement)");
  CLI::Option* exit_when_done = cmd->add_flag(
      "--exit-when-done", args->exit_when_done,
      "Exit when the experiment stops (stop requested, or every process silent for --stale-after)");
  cmd->add_option("--settle", args->settle_s, "With --once: seconds to wait after every role was heard")
      ->capture_default_str()
      ->needs(once);
  once->excludes(refresh)->excludes(plain)->excludes(exit_when_done);
  json->excludes(plain);
  cmd->add_option("--timeout", args->timeout_s,
                  "Fail when nothing is heard within this many seconds (default 10 with --once, else wait forever)");
  CLI::Option* record = cmd->add_option("--record", args->record_dir,
                  "Also keep every process's stats over time in DIR/services.csv and TensorBoard scalars in "
                  "DIR/services/ (what `camrl run` writes into its run directory; for deployments without it, "
                  "e.g. docker-compose or several hosts)");
  cmd->add_option("--record-every", args->record_every_s, "Seconds between --record rows")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str()
      ->needs(record);
  cmd->add_option("--stale-after", args->stale_after_s, "Seconds of silence after which a process is shown as stale")
      ->capture_default_str();
  cmd->callback([args] { ExitOnError("monitor", RunMonitor(*args)); });
}

}  // namespace camrl::cli
