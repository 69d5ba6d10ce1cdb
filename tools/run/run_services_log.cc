#include "tools/run/run_services_log.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "common/messages/stats_schema.h"
#include "common/tb/csv_tail.h"
#include "common/tb/tb_writer.h"
#include "tools/plot/plot.h"  // kServicesCsvHeader, shared with the reader

namespace camrl::cli {

namespace fs = std::filesystem;

StatusOr<std::unique_ptr<ServicesLog>> ServicesLog::Open(const std::string& run_dir) {
  const std::string csv_path = (fs::path(run_dir) / "services.csv").string();
  std::error_code ec;
  fs::create_directories(run_dir, ec);  // nothing to do, and no error, when it exists
  if (ec) return UnavailableError(csv_path + ": cannot create its directory: " + ec.message());
  const bool fresh = !fs::exists(csv_path, ec) || fs::file_size(csv_path, ec) == 0;
  const double wall_offset_s = tb::LastCsvNumber(csv_path, "wall_s").value_or(0.0);
  std::FILE* csv = std::fopen(csv_path.c_str(), "a");
  if (csv == nullptr) return UnavailableError(csv_path + ": cannot open: " + std::strerror(errno));
  if (fresh && std::fprintf(csv, "%s\n", tb::kServicesCsvHeader) < 0) {
    std::fclose(csv);
    return UnavailableError(csv_path + ": cannot write the header");
  }
  std::fflush(csv);
  std::unique_ptr<tb::TbWriter> tb;
  const fs::path tb_dir = fs::path(run_dir) / "services";
  fs::create_directories(tb_dir, ec);
  if (!ec) {
    StatusOr<tb::TbWriter> w = tb::TbWriter::Open(tb_dir.string());
    if (w.ok()) {
      tb = std::make_unique<tb::TbWriter>(std::move(*w));
    } else {
      std::fprintf(stderr, "camrl: services record: %s; services.csv only\n", w.status().ToString().c_str());
    }
  } else {
    std::fprintf(stderr, "camrl: services record: %s: cannot create (%s); services.csv only\n", tb_dir.c_str(),
                 ec.message().c_str());
  }
  auto log = std::unique_ptr<ServicesLog>(new ServicesLog(csv, csv_path, std::move(tb)));
  log->wall_offset_s_ = wall_offset_s;
  return log;
}

ServicesLog::ServicesLog(std::FILE* csv, std::string csv_path, std::unique_ptr<tb::TbWriter> tb)
    : csv_(csv), csv_path_(std::move(csv_path)), tb_(std::move(tb)) {}

ServicesLog::~ServicesLog() {
  if (csv_ != nullptr) std::fclose(csv_);
}

std::string ServicesLog::ServiceName(const std::string& role, std::uint32_t id) {
  if (role == "actor" || id != 0) return role + "-" + std::to_string(id);
  return role;
}

void ServicesLog::NoteError(const std::string& what) {
  if (write_errors_++ == 0) {
    std::fprintf(stderr, "camrl: services record: %s (the run goes on; further failures are only counted)\n",
                 what.c_str());
  }
}

std::size_t ServicesLog::Record(const std::vector<transport::RoleStats>& latest, double wall_s) {
  // The learner's update count first, so every service recorded now shares its step.
  for (const transport::RoleStats& r : latest) {
    if (r.role == "learner") step_ = static_cast<std::int64_t>(r.Get(stats::learner::kUpdates, static_cast<double>(step_)));
  }
  std::size_t written = 0;
  for (const transport::RoleStats& r : latest) {
    auto [it, inserted] = recorded_.try_emplace({r.role, r.id}, r.time_ns);
    if (!inserted) {
      if (it->second == r.time_ns) continue;  // nothing new from this service
      it->second = r.time_ns;
    }
    const std::string name = ServiceName(r.role, r.id);
    std::vector<tb::Scalar> scalars;
    scalars.reserve(r.values.size());
    bool failed = false;
    for (const auto& [key, value] : r.values) {
      if (std::fprintf(csv_, "%.3f,%s,%u,%s,%.9g\n", wall_s + wall_offset_s_, r.role.c_str(), r.id, key.c_str(), value) < 0) {
        failed = true;
      } else {
        ++written;
      }
      scalars.push_back({name + "/" + key, value});
    }
    if (failed) NoteError(csv_path_ + ": write failed: " + std::strerror(errno));
    if (tb_ && !scalars.empty()) {
      auto [last, first] = last_step_.try_emplace(name, step_);
      if (!first) last->second = std::max(step_, last->second + 1);
      Status s = tb_->Write(last->second, scalars);
      if (!s.ok()) NoteError(s.ToString());
    }
  }
  if (std::fflush(csv_) != 0) NoteError(csv_path_ + ": flush failed: " + std::strerror(errno));
  rows_ += written;
  return written;
}

}  // namespace camrl::cli
