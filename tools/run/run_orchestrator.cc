#include "tools/run/run_orchestrator.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/cli/progress.h"
#include "tools/run/run_accounting.h"
#include "tools/run/run_process.h"
#include "tools/run/run_progress.h"
#include "tools/run/run_services_log.h"
#include "common/transport/control_channel.h"
#include "common/transport/participant.h"
#include "common/transport/stats_channel.h"

namespace camrl::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Child {
  std::string role;                  // "replay", "learner", "actor-3"
  std::vector<std::string> argv;
  std::string log;
  std::unique_ptr<ChildProcess> process;
  int restarts = 0;
  Clock::time_point restart_at{};    // when a crashed child is due to be started again
  bool waiting_restart = false;
  bool done = false;                 // exited 0 after the stop on the control topic
};

class Orchestrator {
 public:
  Orchestrator(const RunPlan& plan, const std::atomic<int>* signal_number)
      : plan_(plan), signal_(signal_number) {}

  Status Run();

 private:
  Status StartChild(Child* c, bool append);
  Status ChildFailed(const Child& c);
  void StopAll(milliseconds grace);
  void ShowProgress();
  void ReportAccounting();
  void RecordServices();
  Status Finish();

  const RunPlan& plan_;
  const std::atomic<int>* signal_;
  std::vector<Child> children_;  // [0] replay, [1] learner, then actors
  std::unique_ptr<transport::StatsSubscriber> stats_;
  std::unique_ptr<ServicesLog> services_;  // null when run.services_log_every_s is 0
  std::unique_ptr<transport::ControlChannel> control_;  // sees the learner's stop
  bool stop_seen_ = false;            // the learner's stop was seen while it still ran
  Clock::time_point stop_seen_at_{};
  ProgressLine line_;
  Clock::time_point start_ = Clock::now();
  milliseconds grace_{10000};
};

Status Orchestrator::StartChild(Child* c, bool append) {
  ChildOptions o;
  o.log_path = c->log;
  o.append_log = append;
  CAMRL_ASSIGN_OR_RETURN(c->process, ChildProcess::Start(c->argv, o));
  c->waiting_restart = false;
  return Status::Ok();
}

void Orchestrator::StopAll(milliseconds grace) {
  // SIGTERM to everyone at once, then one shared grace period, then SIGKILL.
  for (Child& c : children_) {
    if (c.process && c.process->running()) c.process->Signal(SIGTERM);
  }
  const auto deadline = Clock::now() + grace;
  for (Child& c : children_) {
    if (!c.process) continue;
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
    if (!c.process->WaitFor(std::max(left, milliseconds(0)))) {
      line_.Break();
      std::fprintf(stderr, "camrl run: %s did not stop within %.1f s: SIGKILL\n", c.role.c_str(),
                   grace.count() / 1000.0);
      c.process->Stop(milliseconds(0));
    }
  }
}

Status Orchestrator::ChildFailed(const Child& c) {
  line_.Break();
  std::fprintf(stderr, "camrl run: %s %s; last lines of %s:\n%s", c.role.c_str(),
               c.process->DescribeExit().c_str(), c.log.c_str(), TailOfFile(c.log, 15).c_str());
  return UnavailableError(c.role + " " + c.process->DescribeExit() + " (log: " + c.log + ")");
}

void Orchestrator::ShowProgress() {
  if (!stats_) return;
  const double total = static_cast<double>(plan_.config.learner().total_updates());
  std::string line = FormatProgress(SummarizeStats(stats_->Latest(), Since(start_), total));
  int restarts = 0;
  for (const Child& c : children_) restarts += c.restarts;
  if (restarts > 0) line += " | restarts " + std::to_string(restarts);
  line_.Draw(line);
}

void Orchestrator::RecordServices() {
  if (services_ && stats_) services_->Record(stats_->Latest(), Since(start_));
}

void Orchestrator::ReportAccounting() { ReportRunAccounting(plan_); }

Status Orchestrator::Finish() {
  // The learner requested the stop: the others exit on their own.
  const auto deadline = Clock::now() + grace_;
  Status failure;
  for (std::size_t i = 0; i < children_.size(); ++i) {
    Child& c = children_[i];
    if (i == 1 || !c.process || c.waiting_restart) continue;
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
    if (!c.process->WaitFor(std::max(left, milliseconds(0)))) {
      line_.Break();
      std::fprintf(stderr, "camrl run: %s still running %.1f s after the learner finished: stopping it\n",
                   c.role.c_str(), grace_.count() / 1000.0);
      c.process->Stop(grace_);
    } else if (!c.process->succeeded() && failure.ok()) {
      failure = ChildFailed(c);
    }
  }
  ShowProgress();
  line_.Break();
  RecordServices();
  ReportAccounting();
  CAMRL_RETURN_IF_ERROR(PrintEvaluation(plan_, Since(start_)));
  return failure;
}

Status Orchestrator::Run() {
  const RunConfig& rc = plan_.config.run();
  grace_ = milliseconds(static_cast<long>(std::lround(rc.stop_timeout_s() * 1000.0)));
  std::error_code ec;
  fs::create_directories(fs::path(plan_.run_dir) / "logs", ec);
  if (ec) return InternalError(plan_.run_dir + "/logs: cannot create: " + ec.message());
  fs::create_directories(AccountingDir(plan_), ec);
  if (ec) return InternalError(AccountingDir(plan_) + ": cannot create: " + ec.message());
  CAMRL_RETURN_IF_ERROR(WriteChildConfig(plan_));

  CAMRL_ASSIGN_OR_RETURN(transport::Participant participant,
                         transport::Participant::Create(plan_.config.domain_id(), plan_.config.name()));
  CAMRL_ASSIGN_OR_RETURN(stats_, transport::StatsSubscriber::Create(participant));
  CAMRL_ASSIGN_OR_RETURN(control_, transport::ControlChannel::Create(participant));
  if (rc.services_log_every_s() > 0) {
    StatusOr<std::unique_ptr<ServicesLog>> log = ServicesLog::Open(plan_.run_dir);
    if (log.ok()) {
      services_ = std::move(*log);
    } else {  // monitoring must not stop the run
      std::fprintf(stderr, "camrl run: no services record: %s\n", log.status().ToString().c_str());
    }
  }

  auto add = [&](const std::string& role, std::vector<std::string> argv) {
    Child c;
    c.role = role;
    c.argv = std::move(argv);
    c.log = LogPath(plan_, role);
    children_.push_back(std::move(c));
  };
  add("replay", ReplayCommand(plan_));
  add("learner", LearnerCommand(plan_));
  for (int i = 0; i < plan_.actors; ++i) add("actor-" + std::to_string(i), ActorCommand(plan_, i));
  std::printf("camrl run: experiment '%s' on DDS domain %u: replay, learner, %d actor(s); logs in %s/logs\n",
              plan_.config.name().c_str(), plan_.config.domain_id(), plan_.actors, plan_.run_dir.c_str());
  std::printf("camrl run: watch it live with `camrl monitor --experiment %s --domain %u`; TensorBoard files "
              "and metrics.csv in %s (`camrl plot %s --out curves.png`)\n",
              plan_.config.name().c_str(), plan_.config.domain_id(), plan_.run_dir.c_str(), plan_.run_dir.c_str());
  if (services_) {
    std::printf("camrl run: every service's stats every %g s in %s (and TensorBoard, %s/services)\n",
                rc.services_log_every_s(), services_->csv_path().c_str(), plan_.run_dir.c_str());
  }
  std::fflush(stdout);
  for (Child& c : children_) {
    Status s = StartChild(&c, false);
    if (!s.ok()) {
      StopAll(grace_);
      return s.WithContext("starting " + c.role);
    }
  }

  const double period = std::max(0.1, static_cast<double>(rc.progress_every_s()));
  auto last_progress = Clock::now();
  const double services_period = rc.services_log_every_s();
  auto last_services = Clock::now();
  const bool restart = rc.restart_policy() == "on-failure";
  for (;;) {
    if (const int sig = signal_->load(); sig != 0) {
      line_.Break();
      std::printf("camrl run: %s received: stopping every child\n", strsignal(sig));
      std::fflush(stdout);
      StopAll(grace_);
      RecordServices();
      ReportAccounting();
      return CancelledError(std::string("stopped by ") + strsignal(sig));
    }
    for (std::size_t i = 0; i < children_.size(); ++i) {
      Child& c = children_[i];
      if (c.waiting_restart) {
        if (Clock::now() >= c.restart_at) {
          line_.Break();
          std::printf("camrl run: restarting %s (restart %d of %u)%s\n", c.role.c_str(), c.restarts,
                      rc.max_restarts(),
                      i == 0   ? ": it restores its snapshot"
                      : i == 1 ? ": it resumes from its newest checkpoint"
                               : ": it takes the newest weights");
          std::fflush(stdout);
          Status s = StartChild(&c, true);
          if (!s.ok()) {
            StopAll(grace_);
            return s.WithContext("restarting " + c.role);
          }
        }
        continue;
      }
      if (c.done || c.process->running()) continue;
      if (i == 1 && c.process->succeeded()) return Finish();
      // After the learner's stop the others may exit before the learner does.
      if (i != 1 && c.process->succeeded() && control_->stop_requested()) {
        c.done = true;
        continue;
      }
      if (restart && c.restarts < static_cast<int>(rc.max_restarts()) && !control_->stop_requested()) {
        const double backoff = rc.restart_backoff_s() * std::pow(2.0, c.restarts);
        ++c.restarts;
        c.waiting_restart = true;
        c.restart_at = Clock::now() + milliseconds(static_cast<long>(backoff * 1000));
        line_.Break();
        std::printf("camrl run: %s %s; restarting in %.1f s (see %s)\n", c.role.c_str(),
                    c.process->DescribeExit().c_str(), backoff, c.log.c_str());
        std::fflush(stdout);
        continue;
      }
      Status failure = ChildFailed(c);
      StopAll(grace_);
      return failure;
    }
    // The learner requests the stop only after writing its table, so it should exit right
    // after; one that hangs there must not keep the run waiting forever.
    if (control_->stop_requested() && children_[1].process->running()) {
      if (!stop_seen_) {
        stop_seen_ = true;
        stop_seen_at_ = Clock::now();
      } else if (Clock::now() - stop_seen_at_ > std::max(grace_, milliseconds(60000))) {
        line_.Break();
        std::fprintf(stderr, "camrl run: the learner requested the stop but is still running a "
                     "minute later: stopping every child (see %s)\n", children_[1].log.c_str());
        StopAll(grace_);
        return DeadlineExceededError("the learner did not exit after requesting the stop (log: " +
                                     children_[1].log + ")");
      }
    }
    if (Since(last_progress) >= period) {
      last_progress = Clock::now();
      ShowProgress();
    }
    if (services_ && Since(last_services) >= services_period) {
      last_services = Clock::now();
      RecordServices();
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
}

}  // namespace

void ReportRunAccounting(const RunPlan& plan) {
  const RunAccount a = ComputeRunAccount(AccountingDir(plan), plan.actors);
  const std::string path = (fs::path(plan.run_dir) / "accounting.json").string();
  std::ofstream(path, std::ios::trunc) << RunAccountJson(a);
  std::printf("camrl run: %s; per actor in %s\n", FormatRunAccount(a).c_str(), path.c_str());
  for (const std::string& p : a.problems) std::printf("camrl run: accounting note: %s\n", p.c_str());
  std::fflush(stdout);
}

Status PrintEvaluation(const RunPlan& plan, double elapsed_s) {
  const fs::path eval = fs::path(plan.run_dir) / "eval.md";
  std::ifstream in(eval);
  if (!in) return NotFoundError(eval.string() + ": the learner finished but wrote no evaluation table");
  std::stringstream text;
  text << in.rdbuf();
  std::printf("\ncamrl run: finished in %s; evaluation (%s):\n\n%s\n", FormatSeconds(elapsed_s).c_str(),
              eval.string().c_str(), text.str().c_str());
  std::fflush(stdout);
  return Status::Ok();
}

Status Orchestrate(const RunPlan& plan, const std::atomic<int>* signal_number) {
  Orchestrator o(plan, signal_number);
  return o.Run();
}

}  // namespace camrl::cli
