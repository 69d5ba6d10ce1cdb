#include "learner/learner_service.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "common/cli/progress.h"
#include "common/config/config.h"
#include "common/messages/stats_schema.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "learner/network_agents.h"

namespace camrl::learner {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string Join(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).string();
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Reads a number from the checkpoint's extra map; `fallback` when absent, malformed, not
// finite or beyond +-2^53 (so the integer counters cast from it are always defined).
double ExtraNumber(const nn::LearnerState& s, const std::string& key, double fallback) {
  auto it = s.extra.find(key);
  if (it == s.extra.end()) return fallback;
  char* end = nullptr;
  double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v) || std::fabs(v) > 9007199254740992.0) {
    return fallback;
  }
  return v;
}

// "a/b" of an evaluation: tilt/pan (DCS) or position/zoom (CCS).
void EvalPair(const env::EvalResult& r, double* a, double* b) {
  const bool dcs = r.kind == env::EnvKind::kDcs;
  *a = dcs ? r.tilt_error_deg : r.position_error_px;
  *b = dcs ? r.pan_error_deg : r.zoom_error_px;
}

}  // namespace

StatusOr<std::unique_ptr<LearnerService>> LearnerService::Create(const ExperimentConfig& config,
                                                                 Splits splits,
                                                                 const ServiceOptions& options) {
  if (splits.train == nullptr) return InvalidArgumentError("learner: no train split");
  if (options.run_dir.empty()) return InvalidArgumentError("learner: empty run directory");
  std::unique_ptr<LearnerService> s(new LearnerService());
  s->config_ = config;
  s->splits_ = std::move(splits);
  s->options_ = options;
  CAMRL_ASSIGN_OR_RETURN(s->core_, LearnerCore::Create(config));
  // Randomised frames are for training; best-model selection and the final table use the
  // paper's frames, so they stay comparable with the paper and with unrandomised runs.
  CAMRL_ASSIGN_OR_RETURN(s->eval_options_.env, EvaluationEnvOptionsFromConfig(config));
  s->eval_options_.episodes = static_cast<int>(config.learner().eval_episodes());
  s->eval_options_.seed = config.learner().eval_seed();
  s->eval_options_.batch = std::max(1, options.eval_batch);
  if (s->eval_options_.episodes < 1) {
    return InvalidArgumentError("learner.eval_episodes: must be >= 1");
  }
  s->best_score_ = std::numeric_limits<double>::infinity();
  s->start_ = Clock::now();
  return s;
}

LearnerService::~LearnerService() = default;

double LearnerService::Seconds() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

nn::LearnerState LearnerService::SnapshotWithExtra() const {
  nn::LearnerState state = core_->Snapshot();
  state.env_steps = static_cast<std::int64_t>(env_steps_);
  state.extra["weights_version"] = std::to_string(weights_version_);
  if (best_update_ >= 0) {
    state.extra["best_score"] = Num(best_score_);
    state.extra["best_update"] = std::to_string(best_update_);
  }
  if (last_eval_) {
    double a, b;
    EvalPair(*last_eval_, &a, &b);
    state.extra["last_eval_update"] = std::to_string(last_eval_update_);
    state.extra["last_eval_a"] = Num(a);
    state.extra["last_eval_b"] = Num(b);
    state.extra["last_eval_final_error"] = Num(last_eval_->mean_final_error);
  }
  return state;
}

Status LearnerService::Resume() {
  CAMRL_ASSIGN_OR_RETURN(
      std::optional<ResumePoint> point,
      ResumeFromNewestValid(options_.run_dir,
                            [this](const nn::LearnerState& s) { return core_->Restore(s); }));
  if (!point) return Status::Ok();
  for (const std::string& w : point->warnings) {
    std::fprintf(options_.err, "camrl learner: warning: %s\n", w.c_str());
  }
  const nn::LearnerState& s = point->state;
  env_steps_ = static_cast<std::uint64_t>(std::max<std::int64_t>(0, s.env_steps));
  best_update_ = static_cast<std::int64_t>(ExtraNumber(s, "best_update", -1));
  if (best_update_ >= 0) best_score_ = ExtraNumber(s, "best_score", best_score_);
  last_eval_update_ = static_cast<std::int64_t>(ExtraNumber(s, "last_eval_update", -1));
  if (last_eval_update_ >= 0) {
    env::EvalResult r;
    r.kind = core_->kind();
    const double a = ExtraNumber(s, "last_eval_a", 0), b = ExtraNumber(s, "last_eval_b", 0);
    if (r.kind == env::EnvKind::kDcs) {
      r.tilt_error_deg = a;
      r.pan_error_deg = b;
    } else {
      r.position_error_px = a;
      r.zoom_error_px = b;
    }
    r.mean_final_error = ExtraNumber(s, "last_eval_final_error", 0);
    last_eval_ = r;
  }
  // Versions must exceed whatever a previous life published after this checkpoint (at
  // most checkpoint_every updates' worth), or actors would ignore them as stale.
  const std::uint64_t every = std::max<std::uint32_t>(1, config_.learner().publish_weights_every());
  const std::uint64_t since = config_.learner().checkpoint_every() / every + 1;
  weights_version_ = static_cast<std::uint64_t>(std::max(0.0, ExtraNumber(s, "weights_version", 0))) + since;
  last_checkpoint_step_ = core_->step();
  if (!options_.quiet) {
    std::fprintf(options_.out, "learner: resumed from %s at update %" PRId64 " (env steps %" PRIu64
                 ", best score %.3f at update %" PRId64 ")\n",
                 point->path.c_str(), core_->step(), env_steps_,
                 best_update_ >= 0 ? best_score_ : NAN, best_update_);
  }
  return Status::Ok();
}

Status LearnerService::Publish(ServiceLink* link) {
  transport::Weights w;
  w.version = ++weights_version_;
  w.learner_step = static_cast<std::uint64_t>(core_->step());
  w.architecture_hash = core_->architecture_hash();
  const std::string payload = core_->SerializeOnlineWeights(static_cast<std::int64_t>(w.version));
  w.payload.assign(payload.begin(), payload.end());
  return link->PublishWeights(&w).WithContext("publishing weights");
}

Status LearnerService::SaveCheckpoint() {
  CAMRL_RETURN_IF_ERROR(
      SaveStepCheckpoint(options_.run_dir, SnapshotWithExtra(), options_.keep_checkpoints));
  last_checkpoint_step_ = core_->step();
  return Status::Ok();
}

Status LearnerService::EvaluateAndSelect(MetricsCsv::Row* row) {
  const double t0 = Seconds();
  // Selection looks at the held-out validation persons when there are any, so that
  // best.ckpt is the agent that does best on persons it never trained on.
  const bool validation = splits_.val != nullptr;
  StatusOr<env::EvalResult> r = core_->Evaluate(validation ? splits_.val : splits_.train, eval_options_);
  if (!r.ok()) return r.status().WithContext("evaluation");
  std::optional<env::EvalResult> on_train;
  if (validation) {
    StatusOr<env::EvalResult> t = core_->Evaluate(splits_.train, eval_options_);
    if (!t.ok()) return t.status().WithContext("evaluation on the train persons");
    on_train = std::move(t).value();
  }
  const std::int64_t step = core_->step();
  const double score = EvalScore(*r);
  last_eval_ = *r;
  last_eval_update_ = step;
  const bool best = score < best_score_;
  if (best) {
    best_score_ = score;
    best_update_ = step;
    CAMRL_RETURN_IF_ERROR(checkpoint::SaveCheckpointFile(Join(options_.run_dir, "best.ckpt"),
                                                         SnapshotWithExtra()));
  }
  double a, b;
  EvalPair(*r, &a, &b);
  if (!options_.quiet) {
    const bool dcs = r->kind == env::EnvKind::kDcs;
    std::string train_part;
    if (on_train) {
      double ta, tb;
      EvalPair(*on_train, &ta, &tb);
      char buf[96];
      std::snprintf(buf, sizeof buf, "; train %.2f/%.2f", ta, tb);
      train_part = buf;
    }
    const std::string where = validation ? "val persons " + splits_.val_persons : std::string("train");
    std::fprintf(options_.out,
                 "learner: eval @ update %" PRId64 " (%s, %d episodes, %.1f s): %s %.2f/%.2f %s, "
                 "final error %.4f%s%s\n",
                 step, where.c_str(), r->episodes, Seconds() - t0, dcs ? "tilt/pan" : "position/zoom", a, b,
                 dcs ? "deg" : "px", r->mean_final_error, train_part.c_str(),
                 best ? "  (best so far: best.ckpt)" : "");
    std::fflush(options_.out);
  }
  if (row == nullptr) return Status::Ok();
  row->has_eval = true;
  row->eval_score = score;
  row->eval_a = a;
  row->eval_b = b;
  row->eval_mean_final_error = r->mean_final_error;
  row->eval_mean_episode_reward = r->mean_episode_reward;
  if (on_train) {
    row->train_eval_score = EvalScore(*on_train);
    EvalPair(*on_train, &row->train_eval_a, &row->train_eval_b);
    row->train_eval_mean_final_error = on_train->mean_final_error;
  }
  return Status::Ok();
}

MetricsCsv::Row LearnerService::TakeTrainRow() {
  MetricsCsv::Row row;
  row.update = core_->step();
  row.has_train = acc_n_ > 0;
  if (row.has_train) {
    row.env_steps = env_steps_;
    row.loss = acc_loss_ / acc_n_;
    row.mean_q = acc_q_ / acc_n_;
    row.updates_per_s = updates_per_s_;
  }
  acc_loss_ = acc_q_ = 0;
  acc_n_ = 0;
  return row;
}

StatValues LearnerService::Stats(const BatchSource& source) const {
  StatValues v = {{stats::learner::kUpdates.name, static_cast<double>(core_->step())},
                  {stats::learner::kUpdatesPerS.name, updates_per_s_},
                  {stats::learner::kLoss.name, last_loss_},
                  {stats::learner::kMeanQ.name, last_mean_q_},
                  {stats::learner::kWeightsVersion.name, static_cast<double>(weights_version_)},
                  {stats::learner::kReplaySize.name, static_cast<double>(replay_size_)},
                  {stats::learner::kEnvSteps.name, static_cast<double>(env_steps_)},
                  {stats::learner::kTotalUpdates.name, static_cast<double>(config_.learner().total_updates())},
                  {stats::learner::kRejectedBatches.name, static_cast<double>(rejected_batches_)},
                  {stats::learner::kBestScore.name, best_update_ >= 0 ? best_score_ : -1.0},
                  {stats::learner::kBestUpdate.name, static_cast<double>(best_update_)}};
  if (last_eval_) {
    double a, b;
    EvalPair(*last_eval_, &a, &b);
    const bool dcs = last_eval_->kind == env::EnvKind::kDcs;
    v.push_back({stats::learner::kEvalUpdate.name, static_cast<double>(last_eval_update_)});
    v.push_back({dcs ? stats::learner::kEvalTiltDeg.name : stats::learner::kEvalPositionPx.name, a});
    v.push_back({dcs ? stats::learner::kEvalPanDeg.name : stats::learner::kEvalZoomPx.name, b});
    v.push_back({stats::learner::kEvalFinalError.name, last_eval_->mean_final_error});
  }
  for (const auto& kv : source.Counters()) v.push_back(kv);
  return v;
}

void LearnerService::PrintProgress() {
  if (options_.quiet) return;
  const std::int64_t step = core_->step();
  const std::uint64_t total = config_.learner().total_updates();
  std::string eval = "none yet";
  if (last_eval_) {
    double a, b;
    EvalPair(*last_eval_, &a, &b);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.2f/%.2f @%" PRId64, a, b, last_eval_update_);
    eval = buf;
  }
  const double eta = updates_per_s_ > 0 ? (static_cast<double>(total) - step) / updates_per_s_ : NAN;
  std::fprintf(options_.out,
               "learner: update %" PRId64 "/%" PRIu64 "  %.1f upd/s  loss %.5f  mean Q %.3f  "
               "env steps %" PRIu64 "  last eval %s  ETA %s\n",
               step, total, updates_per_s_, last_loss_, last_mean_q_, env_steps_, eval.c_str(),
               cli::FormatSeconds(eta).c_str());
  std::fflush(options_.out);
}

StatusOr<RunOutcome> LearnerService::Run(BatchSource* source, ServiceLink* link) {
  CAMRL_RETURN_IF_ERROR(EnsureDirectory(options_.run_dir));
  CAMRL_RETURN_IF_ERROR(
      WriteTextFile(Join(options_.run_dir, "config.pbtxt"), config::ToText(config_)));
  CAMRL_RETURN_IF_ERROR(Resume());
  // Each start of a learner in this run directory publishes versions above every earlier
  // start's, 2^32 apart (over a year of updates at 100/s; transport::kWeightsLifeShift), so
  // actors do not drop a restarted learner's weights as stale, also when it died before its
  // first checkpoint and so starts over at update 0.
  std::string life_warning;
  CAMRL_ASSIGN_OR_RETURN(const std::uint64_t life, CountLearnerLife(options_.run_dir, &life_warning));
  if (!life_warning.empty()) std::fprintf(options_.err, "camrl learner: warning: %s\n", life_warning.c_str());
  weights_version_ = std::max(weights_version_, (life - 1) << transport::kWeightsLifeShift);
  CAMRL_ASSIGN_OR_RETURN(MetricsCsv metrics, MetricsCsv::Open(Join(options_.run_dir, "metrics.csv"), splits_.val != nullptr));
  metrics.StartLife(core_->step() + 1);
  CAMRL_RETURN_IF_ERROR(Publish(link));

  const std::int64_t total = static_cast<std::int64_t>(config_.learner().total_updates());
  const std::int64_t publish_every = std::max<std::uint32_t>(1, config_.learner().publish_weights_every());
  const std::int64_t eval_every = config_.learner().eval_every();
  const std::int64_t ckpt_every = config_.learner().checkpoint_every();
  const int metrics_every = std::max(1, options_.metrics_every);
  auto interrupted = [this] { return options_.interrupted != nullptr && options_.interrupted->load(); };

  double last_stats = -1e9, last_progress = Seconds(), last_wait_msg = -1e9;
  double rate_t = Seconds();
  std::int64_t rate_step = core_->step();
  std::string stop_reason;
  while (core_->step() < total) {
    if (interrupted()) {
      stop_reason = "interrupted";
      break;
    }
    if (link->stop_requested()) {
      stop_reason = "stop requested on the control topic";
      break;
    }
    const double now = Seconds();
    if (now - last_stats >= options_.stats_every_s) {
      last_stats = now;
      link->PublishStats(Stats(*source));  // best effort: monitoring must not stop training
    }
    if (now - rate_t >= 1.0) {
      updates_per_s_ = (core_->step() - rate_step) / (now - rate_t);
      rate_t = now;
      rate_step = core_->step();
    }
    if (now - last_progress >= options_.progress_every_s) {
      last_progress = now;
      PrintProgress();
    }
    Status st = source->Next(&batch_, options_.next_timeout, options_.interrupted);
    if (st.code() == StatusCode::kDeadlineExceeded) {
      if (!options_.quiet && Seconds() - last_wait_msg >= options_.waiting_every_s) {
        last_wait_msg = Seconds();
        std::fprintf(options_.out, "learner: waiting for samples at update %" PRId64 ": %s\n",
                     core_->step(), st.message().c_str());
        std::fflush(options_.out);
      }
      continue;
    }
    if (st.code() == StatusCode::kCancelled) {
      stop_reason = "interrupted";
      break;
    }
    if (!st.ok()) return st.WithContext("sampling");
    StatusOr<UpdateStats> u = core_->Update(batch_);
    if (!u.ok()) {
      // The transport validates replies; a batch that still does not fit is skipped.
      if (rejected_batches_++ % 100 == 0) {
        std::fprintf(options_.err, "camrl learner: warning: batch rejected (%" PRIu64 " so far): %s\n",
                     rejected_batches_, u.status().message().c_str());
      }
      continue;
    }
    // Never backwards: after a replay restart without a snapshot its count starts again,
    // but the actors' exploration schedule (which also reads this figure) must not.
    env_steps_ = std::max<std::uint64_t>(env_steps_, batch_.inserted_total);
    replay_size_ = batch_.replay_size;
    last_loss_ = u->loss;
    last_mean_q_ = u->mean_q;
    acc_loss_ += u->loss;
    acc_q_ += u->mean_q;
    ++acc_n_;
    const std::int64_t step = core_->step();
    if (step % publish_every == 0) CAMRL_RETURN_IF_ERROR(Publish(link));
    // One metrics row per step at most, so that every TensorBoard tag has one value per
    // step: an evaluation due at the end of an interval goes into that interval's row.
    // The last update is always evaluated (the final table is drawn from best.ckpt), and
    // here rather than after the loop so that it too shares the last row.
    const bool eval_due = (eval_every > 0 && step % eval_every == 0) || step == total;
    if (step % metrics_every == 0 || eval_due) {
      MetricsCsv::Row row = TakeTrainRow();
      if (eval_due) CAMRL_RETURN_IF_ERROR(EvaluateAndSelect(&row));
      row.wall_s = Seconds();
      CAMRL_RETURN_IF_ERROR(metrics.Append(row));
    }
    if (ckpt_every > 0 && step % ckpt_every == 0) CAMRL_RETURN_IF_ERROR(SaveCheckpoint());
  }

  if (!stop_reason.empty()) {
    if (core_->step() > 0 && core_->step() != last_checkpoint_step_) {
      CAMRL_RETURN_IF_ERROR(SaveCheckpoint());
    }
    link->PublishStats(Stats(*source));
    if (!options_.quiet) {
      const std::string saved =
          core_->step() > 0 ? "checkpoint " + Join(options_.run_dir, CheckpointFileName(core_->step()))
                            : std::string("nothing to checkpoint");
      std::fprintf(options_.out, "learner: %s at update %" PRId64 "; %s\n", stop_reason.c_str(),
                   core_->step(), saved.c_str());
    }
    return RunOutcome::kStopped;
  }
  // Reached only without an update in this life (resumed at total_updates), or when no
  // evaluation so far gave a usable score. A step whose evaluation is already in
  // metrics.csv gets no second row.
  if (last_eval_update_ != core_->step()) {
    MetricsCsv::Row row = TakeTrainRow();
    CAMRL_RETURN_IF_ERROR(EvaluateAndSelect(&row));
    row.wall_s = Seconds();
    CAMRL_RETURN_IF_ERROR(metrics.Append(row));
  } else if (best_update_ < 0) {
    CAMRL_RETURN_IF_ERROR(EvaluateAndSelect(nullptr));
  }
  if (core_->step() != last_checkpoint_step_) CAMRL_RETURN_IF_ERROR(SaveCheckpoint());
  link->PublishStats(Stats(*source));
  CAMRL_RETURN_IF_ERROR(FinalReport());
  Status stop = link->RequestStop("learner finished");
  if (!stop.ok()) std::fprintf(options_.err, "camrl learner: warning: %s\n", stop.message().c_str());
  return RunOutcome::kFinished;
}

Status LearnerService::FinalReport() {
  const std::string best = Join(options_.run_dir, "best.ckpt");
  const env::EnvKind kind = core_->kind();
  StatusOr<std::unique_ptr<env::Agent>> agent =
      core_->algorithm() == "ddqn" ? LoadDqnAgent(best, kind) : LoadDdpgAgent(best, kind);
  if (!agent.ok()) return agent.status().WithContext("final evaluation");
  std::unique_ptr<env::Agent> stay = env::MakeStayAgent();

  EvalReport report;
  report.kind = kind;
  report.train_persons = splits_.train_persons;
  report.test_persons = splits_.test_persons;
  report.test_note = splits_.test_note;
  report.val_persons = splits_.val_persons;
  report.checkpoint = best;
  report.best_update = best_update_;
  report.learned.method = MethodName(core_->algorithm(), config_.env().reward());
  if (config_.learner().eval_target()) report.learned.method += ", target network";
  if (config_.learner().eval_ema_tau() > 0.f) {
    std::ostringstream label;
    label << ", moving average (eval_ema_tau " << config_.learner().eval_ema_tau() << ")";
    report.learned.method += label.str();
  }
  report.stay.method = "Stay";
  for (auto [method, a] : {std::pair{&report.learned, agent->get()}, std::pair{&report.stay, stay.get()}}) {
    CAMRL_ASSIGN_OR_RETURN(method->train, env::Evaluate(kind, splits_.train, *a, eval_options_));
    if (splits_.val != nullptr) {
      CAMRL_ASSIGN_OR_RETURN(method->val, env::Evaluate(kind, splits_.val, *a, eval_options_));
    }
    if (splits_.test != nullptr) {
      CAMRL_ASSIGN_OR_RETURN(method->test, env::Evaluate(kind, splits_.test, *a, eval_options_));
    }
  }
  const std::string md = EvalReportMarkdown(report);
  CAMRL_RETURN_IF_ERROR(WriteTextFile(Join(options_.run_dir, "eval.md"), md));
  CAMRL_RETURN_IF_ERROR(WriteTextFile(Join(options_.run_dir, "eval.json"), EvalReportJson(report)));
  if (!options_.quiet) {
    std::fprintf(options_.out, "\n%s\nlearner: finished %" PRId64 " updates in %s; run directory %s\n",
                 md.c_str(), core_->step(), cli::FormatSeconds(Seconds()).c_str(), options_.run_dir.c_str());
    std::fflush(options_.out);
  }
  report_ = std::move(report);
  return Status::Ok();
}

}  // namespace camrl::learner
