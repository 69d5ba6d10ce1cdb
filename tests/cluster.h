// One experiment of the multi-process tests: its domain, unique experiment name, temp
// directory and the roles started by hand (replay, learner, actors) with their logs.
#ifndef CAMRL_TESTS_CLUSTER_H_
#define CAMRL_TESTS_CLUSTER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tests/harness.h"

namespace camrl::tests {

class Cluster {
 public:
  // `domain`: a constant of the test; `tag`: a short name (the experiment is tag_pid).
  Cluster(std::uint32_t domain, const std::string& tag,
          const std::string& config = TestConfig("tiny_dcs.pbtxt"));

  std::uint32_t domain() const { return domain_; }
  const std::string& experiment() const { return experiment_; }
  const std::string& dir() const { return dir_; }
  std::string log(const std::string& role) const { return dir_ + "/" + role + ".log"; }
  std::string run_dir() const { return dir_ + "/run"; }

  cli::ChildProcess& StartReplay();
  cli::ChildProcess& StartLearner(std::uint64_t total_updates);
  cli::ChildProcess& StartActor(int id, int actors, const std::vector<std::string>& extra = {});

  cli::ChildProcess* replay() { return replay_.get(); }
  cli::ChildProcess* learner() { return learner_.get(); }
  cli::ChildProcess* actor(int id) { return actors_.at(id).get(); }

  // The "actor I final: ..." summary of actor I's log.
  std::map<std::string, double> ActorFinal(int id) const;

 private:
  std::vector<std::string> Shared() const;

  std::uint32_t domain_;
  std::string experiment_, dir_, config_, data_;
  std::unique_ptr<cli::ChildProcess> replay_, learner_;
  std::vector<std::unique_ptr<cli::ChildProcess>> actors_;
};

}  // namespace camrl::tests

#endif  // CAMRL_TESTS_CLUSTER_H_
