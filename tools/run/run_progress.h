// The live progress line of `camrl run`, computed from the newest stats of every role
// (stats topic): env steps, updates/s, epsilon, loss, episode error, last evaluation, ETA.
#ifndef CAMRL_TOOLS_RUN_RUN_PROGRESS_H_
#define CAMRL_TOOLS_RUN_RUN_PROGRESS_H_

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "common/messages/messages.h"

namespace camrl::cli {

struct RunProgress {
  double elapsed_s = 0;
  bool have_learner = false, have_replay = false;
  int actors_seen = 0;
  double env_steps = 0;        // replay's transitions_inserted, else the actors' sum
  double actor_steps_per_s = 0;
  double updates = 0, total_updates = 0, updates_per_s = 0;
  double loss = 0;
  double epsilon = -1;         // actor 0's epsilon (or noise sigma); -1 unknown
  bool continuous = false;
  double episode_error = -1;   // mean over actors of mean_final_error; -1 unknown
  double chunks_rejected = 0;
  bool have_eval = false;
  bool eval_dcs = true;
  double eval_a = 0, eval_b = 0, eval_update = 0;
  double eta_s = -1;           // -1 unknown
  // CPU use over each process's last stats interval, in percent of one core (cpu_percent);
  // the actors' is their sum. -1 unknown.
  double learner_cpu = -1, replay_cpu = -1, actors_cpu = -1;
};

RunProgress SummarizeStats(const std::vector<transport::RoleStats>& stats, double elapsed_s,
                           double total_updates);

// "  3m05s | env 12.3k | upd 4.5k/20k 45.1/s | eps 0.82 | loss 0.0123 | ep err 0.081 |
//  eval@4000 3.1/4.6 deg | cpu L 180% R 6% A 5% | ETA 5m48s"
std::string FormatProgress(const RunProgress& p);

// Draws the progress line in place on a terminal, or one line per update otherwise.
class ProgressLine {
 public:
  ProgressLine();
  void Draw(const std::string& line) {
    if (tty_) {
      std::printf("\r%s\033[K", line.c_str());
      open_ = true;
    } else {
      std::printf("%s\n", line.c_str());
    }
    std::fflush(stdout);
  }
  // Ends the line in place before other output.
  void Break() {
    if (open_) std::printf("\n");
    open_ = false;
    std::fflush(stdout);
  }

 private:
  bool tty_;
  bool open_ = false;
};

}  // namespace camrl::cli

#endif  // CAMRL_TOOLS_RUN_RUN_PROGRESS_H_
