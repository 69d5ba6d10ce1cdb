// The learner's run directory:
//   config.pbtxt      the effective config (config::ToText)
//   metrics.csv       one row per metrics interval and evaluation, one per update at most (MetricsCsv)
//   events.out.tfevents.*  the same scalars for TensorBoard (common/tb, best effort)
//   ckpt-<step>.pb    periodic checkpoints, the newest `keep` kept (SaveStepCheckpoint)
//   best.ckpt         the checkpoint of the best evaluation so far (validation split, else train)
//   eval.md, eval.json  the final table (eval_report.h)
//   learner.lives     how many times a learner started here (CountLearnerLife)
// Checkpoint files are written atomically (SaveCheckpointFile: temp + fsync + rename), so
// a crash leaves either the old or the new file, never a torn one; a file corrupted on disk
// is detected by its checksum when loaded.
#ifndef CAMRL_LEARNER_RUN_DIR_H_
#define CAMRL_LEARNER_RUN_DIR_H_

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/nn/learner_state.h"
#include "common/status.h"
#include "common/tb/tb_writer.h"

namespace camrl::learner {

// Creates `dir` (and parents) when missing. Errors name the directory.
Status EnsureDirectory(const std::string& dir);
// Writes `text` to `path` atomically (temp file + rename).
Status WriteTextFile(const std::string& path, const std::string& text);

// learner.lives: how many times a learner has started in `dir`, this start included.
// Reads the count (a missing file is 0), writes it back plus one and returns that. A file
// that does not hold a count is replaced, with a warning in *warning.
StatusOr<std::uint64_t> CountLearnerLife(const std::string& dir, std::string* warning);

struct CheckpointFile {
  std::int64_t step = 0;
  std::string path;
};

// "ckpt-<step>.pb" for a step.
std::string CheckpointFileName(std::int64_t step);
// The ckpt-<step>.pb files of `dir`, oldest (smallest step) first. Other files are ignored;
// a missing directory has none.
std::vector<CheckpointFile> ListCheckpoints(const std::string& dir);

// Saves dir/ckpt-<state.learner_step>.pb, then deletes all but the newest `keep` (>= 1).
Status SaveStepCheckpoint(const std::string& dir, const nn::LearnerState& state, int keep = 2);

struct ResumePoint {
  nn::LearnerState state;
  std::string path;
  std::vector<std::string> warnings;  // one per newer checkpoint that was skipped, and why
};

// Tries the checkpoints of `dir` newest first: loads each and hands it to `apply` (e.g.
// LearnerCore::Restore); the first that loads AND applies wins, every skipped newer one
// leaves a warning. nullopt when `dir` has no checkpoints (a fresh run); DataLoss listing
// every failure when it has some but none is usable (never silently start over).
StatusOr<std::optional<ResumePoint>> ResumeFromNewestValid(
    const std::string& dir, const std::function<Status(const nn::LearnerState&)>& apply);

// metrics.csv: appends rows; writes the header when the file is new or empty. Columns:
//   update,env_steps,loss,mean_q,updates_per_s,eval_score,eval_a,eval_b,eval_mean_final_error,wall_s,
//   eval_mean_episode_reward (the greedy agent's episode reward: Figs. 3-4)
// where eval_a/eval_b are tilt/pan error (degrees) on DCS and position/zoom error (pixels)
// on CCS, on the persons that select best.ckpt: the train split, or the validation split
// when the run has one (Open's `validation`); then, only with a validation split,
//   train_eval_score,train_eval_a,train_eval_b,train_eval_mean_final_error
// the same evaluation on the train persons (the gap between the two is the
// generalisation gap). The eval columns are empty on rows without an evaluation, and the train columns
// (env_steps, loss, mean_q, updates_per_s) on rows without one (Row::has_train).
// Every row also goes to a TensorBoard event file in the same directory, at the row's update
// as the step (tags train/loss, train/mean_q, train/updates_per_s, train/env_steps, and on
// evaluation rows eval/score, eval/a, eval/b, eval/mean_final_error,
// eval/mean_episode_reward, and with a validation split train_eval/score, train_eval/a,
// train_eval/b, train_eval/mean_final_error); every value is written, zeros included. So that each tag has
// one value per step, callers write one row per update (LearnerService puts an evaluation
// into the row of its update) and mark each start of a learner (StartLife). The event file is best effort: a failure to open or write it
// prints one warning to stderr and disables it; the CSV is what must not fail.
class MetricsCsv {
 public:
  // Appends to `path` (a resumed run keeps its rows), writing the header into a new file.
  // The wall_s of rows appended continues from the file's last row: seconds the learner has
  // run, summed over its attempts.
  // `validation`: the run has a validation split, so rows carry the train_eval columns.
  static StatusOr<MetricsCsv> Open(const std::string& path, bool validation = false);
  MetricsCsv(MetricsCsv&& other) noexcept;
  MetricsCsv& operator=(MetricsCsv&& other) noexcept;
  ~MetricsCsv();

  struct Row {
    std::int64_t update = 0;
    bool has_train = true;  // false: no update since the previous row, no train columns
    std::uint64_t env_steps = 0;
    double loss = 0, mean_q = 0, updates_per_s = 0;
    bool has_eval = false;
    double eval_score = 0, eval_a = 0, eval_b = 0, eval_mean_final_error = 0;
    double eval_mean_episode_reward = 0;
    double wall_s = 0;
    // With a validation split: the evaluation's figures on the train persons.
    double train_eval_score = 0, train_eval_a = 0, train_eval_b = 0, train_eval_mean_final_error = 0;
  };
  static const char* Header();
  // What a run with a validation split appends to Header() (it starts with a comma).
  static const char* ValidationColumns();
  static std::string Format(const Row& row, bool validation = false);
  // Appends and flushes one row.
  Status Append(const Row& row);
  // Marks the start of a learner's life in this directory that goes on after update
  // `step - 1` (its checkpoint's, or 0); call once, before the life's first Append.
  // TensorBoard takes the first life's mark as the start of the run and each later one as a
  // restart: it forgets what it has of the earlier lives from `step` on, which the new life
  // writes again, so that no tag gets two values at one step. metrics.csv keeps every row;
  // there an update that goes back marks a restart.
  void StartLife(std::int64_t step);

 private:
  MetricsCsv(std::FILE* file, std::string path) : file_(file), path_(std::move(path)) {}
  void WriteTensorBoard(const Row& row);
  std::FILE* file_ = nullptr;
  std::string path_;
  bool validation_ = false;
  double wall_offset_s_ = 0;          // the last wall_s in the file when it was opened
  std::unique_ptr<tb::TbWriter> tb_;  // null when disabled
};

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_RUN_DIR_H_
