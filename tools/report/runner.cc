#include "tools/report/runner.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/cli/progress.h"
#include "tools/run/run_process.h"
#include "common/config/config.h"

#include <google/protobuf/util/message_differencer.h>

namespace camrl::report {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The last non-empty line of a log (progress lines may be separated by '\r').
std::string LastLine(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::replace(tail.begin(), tail.end(), '\r', '\n');
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const std::size_t nl = tail.rfind('\n');
  std::string line = nl == std::string::npos ? tail : tail.substr(nl + 1);
  if (line.size() > 150) line = line.substr(0, 150) + "...";
  return line;
}

struct Running {
  const Experiment* e;
  std::string dir;
  RunRecord record;
  Clock::time_point started;
  std::unique_ptr<cli::ChildProcess> child;
};

}  // namespace

RunRecord ReadRecord(const std::string& run_dir) {
  RunRecord r;
  std::ifstream in(fs::path(run_dir) / "reproduce.json");
  if (!in) return r;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return r;  // unreadable record: the experiment simply runs again
  r.finished = j.value("finished", false);
  r.wall_s = j.value("wall_s", 0.0);
  r.attempts = j.value("attempts", 0);
  r.last_error = j.value("last_error", std::string());
  // A record that says finished without the evaluation it finished with is not trusted.
  if (r.finished && !fs::exists(fs::path(run_dir) / "eval.json")) r.finished = false;
  return r;
}

Status WriteRecord(const std::string& run_dir, const RunRecord& r) {
  nlohmann::json j = {{"finished", r.finished}, {"wall_s", r.wall_s}, {"attempts", r.attempts},
                      {"last_error", r.last_error}};
  const fs::path tmp = fs::path(run_dir) / "reproduce.json.tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump(2) << "\n";
    if (!out) return InternalError(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, fs::path(run_dir) / "reproduce.json", ec);
  if (ec) return InternalError(run_dir + "/reproduce.json: " + ec.message());
  return Status::Ok();
}

std::string ConfigDifference(const Experiment& e, const RunnerOptions& o, const std::string& dir) {
  const std::string path = (fs::path(dir) / "experiment.pbtxt").string();
  StatusOr<ExperimentConfig> had = config::LoadConfigUnvalidated(path);
  if (!had.ok()) return "its experiment.pbtxt does not load";
  const ExperimentConfig want = EffectiveConfig(e, o, 0);
  using google::protobuf::util::MessageDifferencer;
  // What decides the result; the domain, the data path, restart policy and security do not.
  if (!MessageDifferencer::Equivalent(had->env(), want.env())) return "env";
  LearnerConfig had_learner = had->learner(), want_learner = want.learner();
  had_learner.clear_threads();
  want_learner.clear_threads();
  if (!MessageDifferencer::Equivalent(had_learner, want_learner)) return "learner";
  if (!MessageDifferencer::Equivalent(had->replay(), want.replay())) return "replay";
  if (!MessageDifferencer::Equivalent(had->actor(), want.actor())) return "actor";
  if (had->run().actors() != want.run().actors()) return "run.actors";
  const auto same = [](const auto& a, const auto& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end());
  };
  if (!same(had->data().train_persons(), want.data().train_persons()) ||
      !same(had->data().test_persons(), want.data().test_persons()) ||
      !same(had->data().val_persons(), want.data().val_persons())) {
    return "data persons";
  }
  return "";
}

namespace {
bool IsCurrent(const RunnerOptions& o, const Experiment& e, const std::string& dir) {
  return ReadRecord(dir).finished && ConfigDifference(e, o, dir).empty();
}
}  // namespace

std::string ResultDir(const RunnerOptions& o, const Experiment& e) {
  const std::string current = CurrentResultDir(o, e);
  return current.empty() ? (fs::path(o.runs_dir) / e.id).string() : current;
}

std::string CurrentResultDir(const RunnerOptions& o, const Experiment& e) {
  const std::string run = (fs::path(o.runs_dir) / e.id).string();
  if (IsCurrent(o, e, run)) return run;
  if (o.archive_dir.empty()) return "";
  const std::string archived = (fs::path(o.archive_dir) / e.id).string();
  return IsCurrent(o, e, archived) ? archived : "";
}

namespace {

void Archive(const RunnerOptions& o, const std::string& id, const std::string& run_dir) {
  if (o.archive_dir.empty()) return;
  const fs::path to = fs::path(o.archive_dir) / id;
  std::error_code ec;
  fs::create_directories(to, ec);
  for (const char* f : {"eval.json", "eval.md", "metrics.csv", "experiment.pbtxt", "reproduce.json"}) {
    if (fs::exists(fs::path(run_dir) / f)) {
      fs::copy_file(fs::path(run_dir) / f, to / f, fs::copy_options::overwrite_existing, ec);
    }
  }
  if (ec) std::fprintf(o.out, "reproduce: warning: archiving %s to %s: %s\n", id.c_str(), to.c_str(), ec.message().c_str());
}

}  // namespace

ExperimentConfig EffectiveConfig(const Experiment& e, const RunnerOptions& o, int domain) {
  ExperimentConfig c = e.config;
  c.set_domain_id(static_cast<std::uint32_t>(domain));
  c.mutable_data()->set_dir(o.data_dir);
  c.mutable_data()->set_synthetic(false);
  if (o.learner_threads > 0 && c.learner().threads() == 0) {
    c.mutable_learner()->set_threads(static_cast<std::uint32_t>(o.learner_threads));
  }
  if (o.max_updates > 0 && c.learner().total_updates() > static_cast<std::uint64_t>(o.max_updates)) {
    c.mutable_learner()->set_total_updates(static_cast<std::uint64_t>(o.max_updates));
    c.mutable_learner()->set_eval_every(
        std::max<std::uint32_t>(1, static_cast<std::uint32_t>(o.max_updates / 2)));
    c.mutable_learner()->set_checkpoint_every(
        std::max<std::uint32_t>(1, static_cast<std::uint32_t>(o.max_updates / 2)));
  }
  return c;
}

bool PersonsPresent(const std::string& data_dir, const std::vector<int>& persons) {
  for (int p : persons) {
    char name[16];
    std::snprintf(name, sizeof name, "Person%02d", p);
    if (!fs::is_directory(fs::path(data_dir) / name)) return false;
  }
  return !persons.empty();
}

StatusOr<std::string> SetAsideStaleRun(const Experiment& e, const RunnerOptions& o) {
  const fs::path run = fs::path(o.runs_dir) / e.id;
  if (!fs::exists(run / "experiment.pbtxt")) return std::string();
  const std::string diff = ConfigDifference(e, o, run.string());
  if (diff.empty()) return std::string();
  fs::path aside = run;
  aside += ".stale";
  std::error_code ec;
  fs::remove_all(aside, ec);
  fs::rename(run, aside, ec);
  if (ec) return InternalError(run.string() + ": cannot move the stale run aside: " + ec.message());
  return e.id + " in " + run.string() + " ran with another config (" + diff +
         " differs from the catalog's): moved to " + aside.string() + ", runs afresh";
}

Status RunExperiments(const std::vector<const Experiment*>& experiments, const RunnerOptions& o) {
  if (o.jobs < 1) return InvalidArgumentError("--jobs must be >= 1");
  if (o.domain_base < 0 || o.domain_base + static_cast<int>(experiments.size()) - 1 > 230) {
    return InvalidArgumentError("--domain-base " + std::to_string(o.domain_base) + " with " +
                                std::to_string(experiments.size()) +
                                " experiments leaves the DDS domain range 0..230");
  }
  std::vector<std::pair<const Experiment*, int>> queue;  // experiment, domain
  int done = 0;
  for (std::size_t k = 0; k < experiments.size(); ++k) {
    const Experiment* e = experiments[k];
    CAMRL_ASSIGN_OR_RETURN(const std::string set_aside, SetAsideStaleRun(*e, o));
    if (!set_aside.empty()) std::fprintf(o.out, "reproduce: %s\n", set_aside.c_str());
    const std::string current = CurrentResultDir(o, *e);
    if (current.empty() && !o.archive_dir.empty()) {
      const std::string archived = (fs::path(o.archive_dir) / e->id).string();
      if (ReadRecord(archived).finished) {
        std::fprintf(o.out, "reproduce: %s finished earlier with another config (%s differs from the catalog's), runs again\n",
                     e->id.c_str(), ConfigDifference(*e, o, archived).c_str());
      }
    }
    const RunRecord r = current.empty() ? RunRecord{} : ReadRecord(current);
    if (r.finished) {
      std::fprintf(o.out, "reproduce: %s finished earlier (%s over %d attempt%s), skipped\n", e->id.c_str(),
                   cli::FormatSeconds(r.wall_s).c_str(), r.attempts, r.attempts == 1 ? "" : "s");
      ++done;
    } else {
      queue.emplace_back(e, o.domain_base + static_cast<int>(k));
    }
  }
  const int total = static_cast<int>(experiments.size());
  std::fprintf(o.out, "reproduce: %d experiment%s to run (%d finished), %d at a time\n",
               static_cast<int>(queue.size()), queue.size() == 1 ? "" : "s", done, o.jobs);
  std::fflush(o.out);
  std::vector<Running> running;
  std::vector<double> durations;  // of runs finished in this invocation, for the ETA
  const Clock::time_point t0 = Clock::now();
  Clock::time_point last_status = t0;
  std::size_t next = 0;
  int failed = 0;
  auto stopping = [&] { return o.stop != nullptr && o.stop->load() != 0; };
  while (next < queue.size() || !running.empty()) {
    while (!stopping() && next < queue.size() && static_cast<int>(running.size()) < o.jobs) {
      const auto [e, domain] = queue[next++];
      Running r{e, (fs::path(o.runs_dir) / e->id).string(), {}, Clock::now(), nullptr};
      std::error_code ec;
      fs::create_directories(r.dir, ec);
      if (ec) return InternalError(r.dir + ": cannot create: " + ec.message());
      r.record = ReadRecord(r.dir);
      const std::string cfg = (fs::path(r.dir) / "experiment.pbtxt").string();
      {
        std::ofstream out(cfg, std::ios::trunc);
        out << "# camrl reproduce: " << e->base << (e->patch.empty() ? "" : " + " + e->patch) << "\n"
            << config::ToText(EffectiveConfig(*e, o, domain));
        if (!out) return InternalError(cfg + ": cannot write");
      }
      r.record.attempts += 1;
      CAMRL_RETURN_IF_ERROR(WriteRecord(r.dir, r.record));
      cli::ChildOptions co;
      co.log_path = (fs::path(r.dir) / "reproduce.log").string();
      co.append_log = true;
      CAMRL_ASSIGN_OR_RETURN(r.child, cli::ChildProcess::Start({o.exe, "run", "--config", cfg, "--run-dir", r.dir,
                                                                 "--domain", std::to_string(domain),
                                                                 "--experiment", e->id},
                                                                co));
      std::fprintf(o.out, "reproduce: started %s (attempt %d, domain %d), log %s\n", e->id.c_str(),
                   r.record.attempts, domain, co.log_path.c_str());
      std::fflush(o.out);
      running.push_back(std::move(r));
    }
    if (stopping()) {
      for (Running& r : running) {
        std::fprintf(o.out, "reproduce: stopping %s (it resumes from its checkpoint next time)\n", r.e->id.c_str());
        r.child->Stop(std::chrono::seconds(60));
        r.record.wall_s += Seconds(Clock::now() - r.started);
        r.record.last_error = "stopped by a signal";
        (void)WriteRecord(r.dir, r.record);
      }
      return CancelledError("stopped; " + std::to_string(done) + "/" + std::to_string(total) +
                            " experiments finished, re-run the same command to resume");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    for (auto it = running.begin(); it != running.end();) {
      if (it->child->running()) {
        ++it;
        continue;
      }
      const double elapsed = Seconds(Clock::now() - it->started);
      it->record.wall_s += elapsed;
      const bool ok = it->child->succeeded() && fs::exists(fs::path(it->dir) / "eval.json");
      it->record.finished = ok;
      it->record.last_error = ok ? "" : it->child->DescribeExit();
      CAMRL_RETURN_IF_ERROR(WriteRecord(it->dir, it->record));
      if (ok) {
        Archive(o, it->e->id, it->dir);
        ++done;
        durations.push_back(elapsed);
        std::fprintf(o.out, "reproduce: finished %s in %s (%d/%d)\n", it->e->id.c_str(), cli::FormatSeconds(elapsed).c_str(),
                     done, total);
      } else {
        ++failed;
        std::fprintf(o.out, "reproduce: %s FAILED (%s); last lines of %s/reproduce.log:\n%s", it->e->id.c_str(),
                     it->child->DescribeExit().c_str(), it->dir.c_str(),
                     cli::TailOfFile(it->dir + "/reproduce.log", 8).c_str());
      }
      std::fflush(o.out);
      it = running.erase(it);
    }
    const Clock::time_point now = Clock::now();
    if (Seconds(now - last_status) >= o.status_every_s && !running.empty()) {
      last_status = now;
      std::string eta = "";
      if (!durations.empty()) {
        double mean = 0;
        for (double d : durations) mean += d;
        mean /= static_cast<double>(durations.size());
        const double left = static_cast<double>(queue.size() - next + running.size()) * mean / o.jobs;
        eta = ", ETA ~" + cli::FormatSeconds(left);
      }
      std::fprintf(o.out, "reproduce %s: %d/%d finished%s\n", cli::FormatSeconds(Seconds(now - t0)).c_str(), done, total,
                   eta.c_str());
      for (Running& r : running) {
        const double el = Seconds(now - r.started);
        RunRecord rec = r.record;
        rec.wall_s += el;
        (void)WriteRecord(r.dir, rec);  // so a killed session still knows the time spent
        std::fprintf(o.out, "  %s (%s): %s\n", r.e->id.c_str(), cli::FormatSeconds(el).c_str(), LastLine(r.dir + "/reproduce.log").c_str());
      }
      std::fflush(o.out);
    }
  }
  std::fprintf(o.out, "reproduce: %d/%d experiments finished%s\n", done, total,
               failed > 0 ? (", " + std::to_string(failed) + " failed (re-run to retry)").c_str() : "");
  return Status::Ok();
}

}  // namespace camrl::report
