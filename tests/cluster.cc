#include "tests/cluster.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace camrl::tests {

Cluster::Cluster(std::uint32_t domain, const std::string& tag, const std::string& config)
    : domain_(domain),
      experiment_(UniqueExperiment(tag)),
      dir_(MakeTempDir(tag)),
      data_(TinyData()) {
  // Every role validates its config on its own, so the data directory goes into the file.
  std::string text = ReadFile(config);
  const std::size_t at = text.find("data {");
  if (at == std::string::npos) {
    std::fprintf(stderr, "Cluster: %s has no 'data {' block\n", config.c_str());
    std::abort();
  }
  text.insert(at + 6, "\n  dir: \"" + data_ + "\"");
  config_ = dir_ + "/config.pbtxt";
  std::ofstream(config_) << text;
}

std::vector<std::string> Cluster::Shared() const {
  return {"--config", config_, "--domain", std::to_string(domain_), "--experiment", experiment_};
}

cli::ChildProcess& Cluster::StartReplay() {
  std::vector<std::string> a = {"replay"};
  for (const auto& s : Shared()) a.push_back(s);
  replay_ = StartCamrl(a, log("replay"));
  return *replay_;
}

cli::ChildProcess& Cluster::StartLearner(std::uint64_t total_updates) {
  std::vector<std::string> a = {"learner"};
  for (const auto& s : Shared()) a.push_back(s);
  a.insert(a.end(), {"--data", data_, "--run-dir", run_dir(), "--total-updates",
                     std::to_string(total_updates)});
  learner_ = StartCamrl(a, log("learner"));
  return *learner_;
}

cli::ChildProcess& Cluster::StartActor(int id, int actors, const std::vector<std::string>& extra) {
  std::vector<std::string> a = {"actor"};
  for (const auto& s : Shared()) a.push_back(s);
  a.insert(a.end(), {"--id", std::to_string(id), "--actors", std::to_string(actors), "--data", data_});
  a.insert(a.end(), extra.begin(), extra.end());
  if (static_cast<int>(actors_.size()) <= id) actors_.resize(id + 1);
  actors_[id] = StartCamrl(a, log("actor-" + std::to_string(id)));
  return *actors_[id];
}

std::map<std::string, double> Cluster::ActorFinal(int id) const {
  return ParseKeyValues(log("actor-" + std::to_string(id)), "actor " + std::to_string(id) + " final:");
}

}  // namespace camrl::tests
