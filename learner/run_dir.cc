#include "learner/run_dir.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/tb/csv_tail.h"

namespace camrl::learner {
namespace fs = std::filesystem;

Status EnsureDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return InvalidArgumentError("run directory " + dir + ": " + ec.message());
  if (!fs::is_directory(dir, ec)) return InvalidArgumentError(dir + ": not a directory");
  return Status::Ok();
}

Status WriteTextFile(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return InvalidArgumentError(tmp + ": cannot open for writing: " + std::strerror(errno));
    out << text;
    out.flush();
    if (!out) return InternalError(tmp + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return InternalError(path + ": rename failed: " + ec.message());
  return Status::Ok();
}

StatusOr<std::uint64_t> CountLearnerLife(const std::string& dir, std::string* warning) {
  const std::string path = (fs::path(dir) / "learner.lives").string();
  std::uint64_t lives = 0;
  std::ifstream in(path);
  if (in) {
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
    const bool digits = !text.empty() && std::isdigit(static_cast<unsigned char>(text[0]));
    if (!digits || errno != 0 || (*end != '\0' && *end != '\n') || v > (1ull << 20)) {
      if (warning != nullptr) *warning = path + ": not a count of learner starts; counting from 1 again";
    } else {
      lives = v;
    }
  }
  ++lives;
  CAMRL_RETURN_IF_ERROR(WriteTextFile(path, std::to_string(lives) + "\n"));
  return lives;
}

std::string CheckpointFileName(std::int64_t step) { return "ckpt-" + std::to_string(step) + ".pb"; }

std::vector<CheckpointFile> ListCheckpoints(const std::string& dir) {
  std::vector<CheckpointFile> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= 8 || name.rfind("ckpt-", 0) != 0 || name.substr(name.size() - 3) != ".pb") {
      continue;
    }
    const std::string digits = name.substr(5, name.size() - 8);
    if (digits.empty() || !std::all_of(digits.begin(), digits.end(), ::isdigit) || digits.size() > 18) {
      continue;
    }
    out.push_back({std::stoll(digits), e.path().string()});
  }
  std::sort(out.begin(), out.end(),
            [](const CheckpointFile& a, const CheckpointFile& b) { return a.step < b.step; });
  return out;
}

Status SaveStepCheckpoint(const std::string& dir, const nn::LearnerState& state, int keep) {
  CAMRL_CHECK(keep >= 1);
  const std::string path = (fs::path(dir) / CheckpointFileName(state.learner_step)).string();
  CAMRL_RETURN_IF_ERROR(checkpoint::SaveCheckpointFile(path, state));
  std::vector<CheckpointFile> files = ListCheckpoints(dir);
  for (std::size_t i = 0; i + keep < files.size(); ++i) {
    std::error_code ec;
    fs::remove(files[i].path, ec);  // best effort: an extra old file is harmless
  }
  return Status::Ok();
}

StatusOr<std::optional<ResumePoint>> ResumeFromNewestValid(
    const std::string& dir, const std::function<Status(const nn::LearnerState&)>& apply) {
  std::vector<CheckpointFile> files = ListCheckpoints(dir);
  if (files.empty()) return std::optional<ResumePoint>();
  std::vector<std::string> failures;
  for (auto it = files.rbegin(); it != files.rend(); ++it) {
    StatusOr<nn::LearnerState> state = checkpoint::LoadCheckpointFile(it->path);
    Status s = state.ok() ? apply(*state) : state.status();
    if (s.ok()) {
      ResumePoint point{std::move(state).value(), it->path, {}};
      for (const std::string& f : failures) point.warnings.push_back("skipped " + f);
      return std::optional<ResumePoint>(std::move(point));
    }
    failures.push_back(it->path + " (" + s.message() + ")");
  }
  std::string all;
  for (const std::string& f : failures) all += (all.empty() ? "" : "; ") + f;
  return DataLossError("run directory " + dir + " has checkpoints but none can be resumed: " + all);
}

StatusOr<MetricsCsv> MetricsCsv::Open(const std::string& path, bool validation) {
  const std::optional<double> resumed_wall_s = tb::LastCsvNumber(path, "wall_s");
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (f == nullptr) return InvalidArgumentError(path + ": cannot open: " + std::strerror(errno));
  if (std::ftell(f) == 0) {
    std::fprintf(f, "%s%s\n", Header(), validation ? ValidationColumns() : "");
    std::fflush(f);
  }
  MetricsCsv m(f, path);
  m.validation_ = validation;
  m.wall_offset_s_ = resumed_wall_s.value_or(0.0);
  const std::string dir = fs::path(path).parent_path().string();
  StatusOr<tb::TbWriter> w = tb::TbWriter::Open(dir.empty() ? "." : dir);
  if (w.ok()) {
    m.tb_ = std::make_unique<tb::TbWriter>(std::move(*w));
  } else {
    std::fprintf(stderr, "camrl learner: warning: no TensorBoard events: %s\n",
                 w.status().message().c_str());
  }
  return m;
}

MetricsCsv::MetricsCsv(MetricsCsv&& o) noexcept
    : file_(o.file_),
      path_(std::move(o.path_)),
      validation_(o.validation_),
      wall_offset_s_(o.wall_offset_s_),
      tb_(std::move(o.tb_)) {
  o.file_ = nullptr;
}

MetricsCsv& MetricsCsv::operator=(MetricsCsv&& o) noexcept {
  if (this != &o) {
    if (file_ != nullptr) std::fclose(file_);
    file_ = o.file_;
    path_ = std::move(o.path_);
    validation_ = o.validation_;
    wall_offset_s_ = o.wall_offset_s_;
    tb_ = std::move(o.tb_);
    o.file_ = nullptr;
  }
  return *this;
}

MetricsCsv::~MetricsCsv() {
  if (file_ != nullptr) std::fclose(file_);
}

const char* MetricsCsv::Header() {
  return "update,env_steps,loss,mean_q,updates_per_s,eval_score,eval_a,eval_b,"
         "eval_mean_final_error,wall_s,eval_mean_episode_reward";
}

const char* MetricsCsv::ValidationColumns() {
  return ",train_eval_score,train_eval_a,train_eval_b,train_eval_mean_final_error";
}

std::string MetricsCsv::Format(const Row& r, bool validation) {
  char buf[512];
  int n = std::snprintf(buf, sizeof buf, "%lld,", static_cast<long long>(r.update));
  if (r.has_train) {
    n += std::snprintf(buf + n, sizeof buf - n, "%llu,%.6g,%.6g,%.2f,",
                       static_cast<unsigned long long>(r.env_steps), r.loss, r.mean_q, r.updates_per_s);
  } else {
    n += std::snprintf(buf + n, sizeof buf - n, ",,,,");
  }
  if (r.has_eval) {
    n += std::snprintf(buf + n, sizeof buf - n, "%.4f,%.4f,%.4f,%.6f,", r.eval_score, r.eval_a,
                       r.eval_b, r.eval_mean_final_error);
  } else {
    n += std::snprintf(buf + n, sizeof buf - n, ",,,,");
  }
  n += std::snprintf(buf + n, sizeof buf - n, "%.3f,", r.wall_s);
  if (r.has_eval) n += std::snprintf(buf + n, sizeof buf - n, "%.4f", r.eval_mean_episode_reward);
  if (validation) {
    if (r.has_eval) {
      std::snprintf(buf + n, sizeof buf - n, ",%.4f,%.4f,%.4f,%.6f", r.train_eval_score, r.train_eval_a,
                    r.train_eval_b, r.train_eval_mean_final_error);
    } else {
      std::snprintf(buf + n, sizeof buf - n, ",,,,");
    }
  }
  return buf;
}

Status MetricsCsv::Append(const Row& row) {
  Row continued = row;
  continued.wall_s += wall_offset_s_;
  const std::string line = Format(continued, validation_) + "\n";
  if (std::fputs(line.c_str(), file_) < 0 || std::fflush(file_) != 0) {
    return InternalError(path_ + ": write failed: " + std::strerror(errno));
  }
  WriteTensorBoard(row);
  return Status::Ok();
}

void MetricsCsv::StartLife(std::int64_t step) {
  if (tb_ == nullptr) return;
  Status st = tb_->WriteSessionStart(step);
  if (!st.ok()) {
    std::fprintf(stderr, "camrl learner: warning: TensorBoard events disabled: %s\n", st.message().c_str());
    tb_.reset();
  }
}

void MetricsCsv::WriteTensorBoard(const Row& r) {
  if (tb_ == nullptr) return;
  std::vector<tb::Scalar> s;
  if (r.has_train) {
    s = {{"train/loss", r.loss},
         {"train/mean_q", r.mean_q},
         {"train/updates_per_s", r.updates_per_s},
         {"train/env_steps", static_cast<double>(r.env_steps)}};
  }
  if (r.has_eval) {
    s.push_back({"eval/score", r.eval_score});
    s.push_back({"eval/a", r.eval_a});
    s.push_back({"eval/b", r.eval_b});
    s.push_back({"eval/mean_final_error", r.eval_mean_final_error});
    s.push_back({"eval/mean_episode_reward", r.eval_mean_episode_reward});
    if (validation_) {
      s.push_back({"train_eval/score", r.train_eval_score});
      s.push_back({"train_eval/a", r.train_eval_a});
      s.push_back({"train_eval/b", r.train_eval_b});
      s.push_back({"train_eval/mean_final_error", r.train_eval_mean_final_error});
    }
  }
  if (s.empty()) return;
  Status st = tb_->Write(r.update, s);
  if (!st.ok()) {
    std::fprintf(stderr, "camrl learner: warning: TensorBoard events disabled: %s\n",
                 st.message().c_str());
    tb_.reset();
  }
}

}  // namespace camrl::learner
