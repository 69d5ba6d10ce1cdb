// The learner service loop, independent of the transport: batches come
// from a BatchSource (the replay over DDS in production, an in-process replay in tests),
// weights, stats and the final stop go out through a ServiceLink.
//
// Run():
//   - prepares the run directory (run_dir.h), writes config.pbtxt, resumes from the newest
//     valid checkpoint when there is one (steps, best evaluation, env steps, weights
//     version continue from it);
//   - publishes weights at once (version 1 on a fresh run), then every
//     learner.publish_weights_every updates;
//   - updates until learner.total_updates; every learner.eval_every updates and at the end
//     evaluates the greedy network on the VALIDATION split (data.val_persons) when there is
//     one, else on the TRAIN split as the paper does, and keeps the best as best.ckpt
//     (lower EvalScore is better; the test split is never looked at during training); with
//     a validation split the train split is evaluated too, for metrics.csv;
//   - checkpoints every learner.checkpoint_every updates (the newest 2 kept) and when
//     stopped by an interrupt or a control stop (then returns OK without the final table);
//   - at the end evaluates best.ckpt beside Stay on every split, writes eval.md and
//     eval.json, prints the table and asks the whole experiment to stop.
#ifndef CAMRL_LEARNER_LEARNER_SERVICE_H_
#define CAMRL_LEARNER_LEARNER_SERVICE_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/env/evaluate.h"
#include "common/status.h"
#include "common/messages/messages.h"
#include "idl/config.pb.h"
#include "learner/eval_report.h"
#include "learner/learner_core.h"
#include "learner/run_dir.h"
#include "learner/splits.h"

namespace camrl::learner {

using StatValues = std::vector<std::pair<std::string, double>>;

// Where training batches come from.
class BatchSource {
 public:
  virtual ~BatchSource() = default;
  // Moves the next batch into *batch (its vectors are reused). DeadlineExceeded after
  // `timeout` with nothing (the message says what is awaited; the caller retries),
  // Cancelled when *cancel becomes true; anything else ends the service.
  virtual Status Next(transport::SampleBatch* batch, std::chrono::milliseconds timeout,
                      const std::atomic<bool>* cancel) = 0;
  // Counters for the stats topic, e.g. {"wait_ns", ...}.
  virtual StatValues Counters() const = 0;
};

// Where the service's outputs go and where a stop comes from.
class ServiceLink {
 public:
  virtual ~ServiceLink() = default;
  virtual Status PublishWeights(transport::Weights* weights) = 0;
  virtual Status PublishStats(const StatValues& values) = 0;
  virtual bool stop_requested() const = 0;
  virtual Status RequestStop(const std::string& reason) = 0;
};

struct ServiceOptions {
  std::string run_dir;                  // required
  bool quiet = false;                   // no progress lines and no final table on `out`
  std::FILE* out = stdout;              // progress and the final table
  std::FILE* err = stderr;              // warnings
  int metrics_every = 100;              // updates per metrics.csv row (plus evaluations between)
  double progress_every_s = 5.0;        // progress line period
  double stats_every_s = 1.0;           // stats publication period
  double waiting_every_s = 5.0;         // "waiting for samples" message period, at most
  std::chrono::milliseconds next_timeout{1000};  // BatchSource::Next timeout
  int eval_batch = 100;                 // episodes stepped together in evaluations
  int keep_checkpoints = 2;             // ckpt-<step>.pb files kept
  const std::atomic<bool>* interrupted = nullptr;  // SIGINT/SIGTERM flag (may be null)
};

enum class RunOutcome { kFinished, kStopped };

class LearnerService {
 public:
  // InvalidArgument for a config the learner cannot use; `splits.train` must be set.
  static StatusOr<std::unique_ptr<LearnerService>> Create(const ExperimentConfig& config,
                                                          Splits splits,
                                                          const ServiceOptions& options);
  ~LearnerService();

  // REQUIRES: called once. Errors: run directory, checkpoint writes, the source failing.
  StatusOr<RunOutcome> Run(BatchSource* source, ServiceLink* link);

  LearnerCore& core() { return *core_; }
  // Best score so far on the selecting split (EvalScore; +inf before the first evaluation).
  double best_score() const { return best_score_; }
  std::int64_t best_update() const { return best_update_; }
  std::uint64_t weights_version() const { return weights_version_; }
  std::uint64_t rejected_batches() const { return rejected_batches_; }
  // The final report (set when Run finished).
  const std::optional<EvalReport>& report() const { return report_; }

 private:
  LearnerService() = default;
  Status Resume();
  nn::LearnerState SnapshotWithExtra() const;
  Status Publish(ServiceLink* link);
  // Evaluates on the selecting split (validation, else train), saves best.ckpt on a new
  // best and, when `row` is not null, fills its eval columns.
  Status EvaluateAndSelect(MetricsCsv::Row* row);
  // A metrics row at the current step with the means of the updates since the previous
  // row (no train columns when there were none), which it then forgets.
  MetricsCsv::Row TakeTrainRow();
  Status SaveCheckpoint();
  Status FinalReport();
  StatValues Stats(const BatchSource& source) const;
  void PrintProgress();
  double Seconds() const;

  ExperimentConfig config_;
  Splits splits_;
  ServiceOptions options_;
  std::unique_ptr<LearnerCore> core_;
  env::EvalOptions eval_options_;
  std::chrono::steady_clock::time_point start_;

  transport::SampleBatch batch_;  // reused for every Next()
  std::uint64_t env_steps_ = 0, replay_size_ = 0;
  std::uint64_t weights_version_ = 0;
  std::uint64_t rejected_batches_ = 0;
  std::int64_t last_checkpoint_step_ = -1;
  double best_score_;
  std::int64_t best_update_ = -1;
  std::optional<env::EvalResult> last_eval_;
  std::int64_t last_eval_update_ = -1;
  // Rolling figures for progress/stats/metrics.
  double last_loss_ = 0, last_mean_q_ = 0, updates_per_s_ = 0;
  double acc_loss_ = 0, acc_q_ = 0;
  int acc_n_ = 0;
  std::optional<EvalReport> report_;
};

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_LEARNER_SERVICE_H_
