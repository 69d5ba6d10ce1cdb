#include "tools/run/run_plan.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>


#include "common/config/config.h"
#include "common/data/synth.h"
#include "common/transport/dds_config.h"

namespace camrl::cli {
namespace fs = std::filesystem;

namespace {

constexpr const char kSynthMarker[] = ".camrl-synthetic";

std::string SynthStamp(const ExperimentConfig& c) {
  std::ostringstream s;
  s << "persons=" << c.data().synthetic_persons() << " seed=" << c.data().synthetic_seed() << "\n";
  return s.str();
}

}  // namespace

StatusOr<RunPlan> MakeRunPlan(const std::string& config_path, const RunOverrides& o,
                              const std::string& exe) {
  RunPlan plan;
  plan.exe = exe;
  plan.config_path = config_path;
  CAMRL_ASSIGN_OR_RETURN(plan.config, config::LoadConfigUnvalidated(config_path));
  ExperimentConfig& c = plan.config;
  if (o.domain >= 0) c.set_domain_id(static_cast<std::uint32_t>(o.domain));
  if (!o.experiment.empty()) c.set_name(o.experiment);
  if (o.total_updates > 0) c.mutable_learner()->set_total_updates(static_cast<std::uint64_t>(o.total_updates));
  if (o.actors > 0) c.mutable_run()->set_actors(static_cast<std::uint32_t>(o.actors));
  if (!o.run_dir.empty()) c.mutable_learner()->set_run_dir(o.run_dir);
  plan.run_dir = !c.learner().run_dir().empty() ? c.learner().run_dir() : "runs/" + c.name();
  c.mutable_learner()->set_run_dir(plan.run_dir);
  if (!o.data.empty()) {
    plan.data_dir = o.data;
  } else if (!c.data().dir().empty()) {
    plan.data_dir = c.data().dir();
  } else if (c.data().synthetic()) {
    plan.data_dir = (fs::path(plan.run_dir) / "data").string();
    plan.synthetic_data = true;
  } else {
    return InvalidArgumentError(config_path + ": data.dir is empty and data.synthetic is false: "
                                "pass --data DIR");
  }
  c.mutable_data()->set_dir(plan.data_dir);
  // A restarted replay restores its snapshot: give it one by default.
  if (c.replay().snapshot_path().empty()) {
    c.mutable_replay()->set_snapshot_path((fs::path(plan.run_dir) / "replay.snapshot").string());
  }
  if (!c.replay().has_snapshot_every_s()) c.mutable_replay()->set_snapshot_every_s(c.run().default_snapshot_every_s());
  CAMRL_RETURN_IF_ERROR(config::Validate(c).WithContext(config_path));
  // security { enabled: true dir: D }: this process and every child it starts authenticate,
  // are access-controlled and encrypt (the children inherit the switch).
  if (c.security().enabled()) transport::EnableDdsSecurity(c.security().dir());
  plan.actors = static_cast<int>(c.run().actors());
  if (plan.actors < 1) return InvalidArgumentError(config_path + ": run.actors: must be at least 1");
  plan.total_updates = o.total_updates;
  plan.child_config_path = (fs::path(plan.run_dir) / "camrl-run.pbtxt").string();
  return plan;
}

Status EnsureSyntheticData(const RunPlan& plan) {
  const fs::path dir(plan.data_dir);
  const std::string stamp = SynthStamp(plan.config);
  {
    std::ifstream in(dir / kSynthMarker);
    std::stringstream have;
    have << in.rdbuf();
    if (in && have.str() == stamp) {
      std::printf("camrl run: synthetic data present in %s (%s)\n", plan.data_dir.c_str(),
                  stamp.substr(0, stamp.size() - 1).c_str());
      return Status::Ok();
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return InternalError(plan.data_dir + ": cannot create directory: " + ec.message());
  fs::remove(dir / kSynthMarker, ec);
  data::SynthOptions so;
  so.persons = static_cast<int>(plan.config.data().synthetic_persons());
  so.seed = plan.config.data().synthetic_seed();
  std::printf("camrl run: generating the synthetic data set (%d persons, seed %llu) into %s ...\n",
              so.persons, static_cast<unsigned long long>(so.seed), plan.data_dir.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  CAMRL_RETURN_IF_ERROR(data::WriteSyntheticHpid(plan.data_dir, so).WithContext("synthetic data"));
  std::ofstream out(dir / kSynthMarker);
  out << stamp;
  if (!out) return InternalError(plan.data_dir + ": cannot write " + kSynthMarker);
  std::printf("camrl run: synthetic data written in %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return Status::Ok();
}

Status WriteChildConfig(const RunPlan& plan) {
  std::error_code ec;
  fs::create_directories(plan.run_dir, ec);
  if (ec) return InternalError(plan.run_dir + ": cannot create directory: " + ec.message());
  std::ofstream out(plan.child_config_path, std::ios::trunc);
  out << "# Written by `camrl run` from " << plan.config_path
      << " with its command-line overrides; every child reads this file.\n"
      << config::ToText(plan.config);
  out.close();
  if (!out) return InternalError(plan.child_config_path + ": cannot write");
  return Status::Ok();
}

namespace {

void AddShared(const RunPlan& p, std::vector<std::string>* a) {
  a->insert(a->end(), {"--config", p.child_config_path, "--domain", std::to_string(p.config.domain_id()),
                       "--experiment", p.config.name()});
}

}  // namespace

std::vector<std::string> ReplayCommand(const RunPlan& p) {
  std::vector<std::string> a = {p.exe, "replay"};
  AddShared(p, &a);
  a.insert(a.end(), {"--accounting", (fs::path(AccountingDir(p)) / "replay.json").string()});
  return a;
}

std::vector<std::string> LearnerCommand(const RunPlan& p) {
  std::vector<std::string> a = {p.exe, "learner"};
  AddShared(p, &a);
  a.insert(a.end(), {"--data", p.data_dir, "--run-dir", p.run_dir});
  if (p.total_updates > 0) a.insert(a.end(), {"--total-updates", std::to_string(p.total_updates)});
  return a;
}

std::vector<std::string> ActorCommand(const RunPlan& p, int id) {
  std::vector<std::string> a = {p.exe, "actor"};
  AddShared(p, &a);
  a.insert(a.end(), {"--id", std::to_string(id), "--actors", std::to_string(p.actors), "--data",
                     p.data_dir, "--ledger",
                     (fs::path(AccountingDir(p)) / ("actor-" + std::to_string(id) + ".ledger")).string()});
  return a;
}

std::string AccountingDir(const RunPlan& p) { return (fs::path(p.run_dir) / "accounting").string(); }

std::string LogPath(const RunPlan& p, const std::string& role) {
  return (fs::path(p.run_dir) / "logs" / (role + ".log")).string();
}

}  // namespace camrl::cli
