// `camrl run`'s record of every service's stats over time, so that a finished run can say how
// its replay, learner and actors behaved while it trained, not just how they ended:
//   <run_dir>/services.csv   wall_s,role,id,key,value: every value of each stats message
//                            recorded (one row per value; a service that published nothing
//                            new since the previous record adds no rows)
//   <run_dir>/services/      TensorBoard scalars "replay/chunks_staged", "actor-1/steps_per_s",
//                            "learner/updates_per_s", ..., every value of services.csv (zeros
//                            included) at the learner's update count as the step, so they
//                            line up with the learner's own curves. A service recorded again
//                            before the learner has moved on (while it waits for samples,
//                            evaluates or after it finished) gets the step after its previous
//                            one instead, so that no tag has two values at one step and the
//                            steps never go back (not even when a restarted learner resumes
//                            from an older checkpoint: this history really happened)
// Writing is best effort: a failed write is counted and reported once, never fatal (the
// run's training must not stop because its monitoring could not write).
#ifndef CAMRL_TOOLS_RUN_RUN_SERVICES_LOG_H_
#define CAMRL_TOOLS_RUN_RUN_SERVICES_LOG_H_

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "common/messages/messages.h"

namespace camrl::tb {
class TbWriter;
}

namespace camrl::cli {

class ServicesLog {
 public:
  // Opens (appends to, when it exists: a resumed run keeps its history) run_dir/services.csv,
  // creating run_dir if needed, and creates a new events file in run_dir/services/. The
  // wall_s written continues from the file's last row (a resumed run's clock goes on).
  static StatusOr<std::unique_ptr<ServicesLog>> Open(const std::string& run_dir);
  ~ServicesLog();
  ServicesLog(const ServicesLog&) = delete;
  ServicesLog& operator=(const ServicesLog&) = delete;

  // Records each message of `latest` that was not recorded before (by its publisher's time).
  // wall_s: seconds since this process started recording; the file gets it plus the last
  // wall_s of the file when it was opened. Returns the rows written by this call.
  std::size_t Record(const std::vector<transport::RoleStats>& latest, double wall_s);

  std::uint64_t rows() const { return rows_; }
  std::uint64_t write_errors() const { return write_errors_; }
  const std::string& csv_path() const { return csv_path_; }

  // "replay", "learner", "actor-3": the name a service's values are filed under (an actor,
  // or any role with a non-zero id, gets its id appended).
  static std::string ServiceName(const std::string& role, std::uint32_t id);

 private:
  ServicesLog(std::FILE* csv, std::string csv_path, std::unique_ptr<tb::TbWriter> tb);
  void NoteError(const std::string& what);

  std::FILE* csv_ = nullptr;
  std::string csv_path_;
  std::unique_ptr<tb::TbWriter> tb_;  // null when its directory could not be created
  std::map<std::pair<std::string, std::uint32_t>, std::uint64_t> recorded_;  // -> time_ns
  std::int64_t step_ = 0;             // the learner's newest update count
  std::map<std::string, std::int64_t> last_step_;  // service name -> step of its last event
  double wall_offset_s_ = 0;          // the file's last wall_s when it was opened
  std::uint64_t rows_ = 0;
  std::uint64_t write_errors_ = 0;
};

}  // namespace camrl::cli

#endif  // CAMRL_TOOLS_RUN_RUN_SERVICES_LOG_H_
