// A child process in its own process group: what `camrl run` starts its roles as, and what
// the multi-process tests use as an RAII guard (the group is SIGKILLed when the object
// dies while it still runs, so a failing test leaves nothing behind).
//
// Thread safety: not thread-safe; owned by one thread (the one that Start()ed it, because
// the child's death signal is tied to that thread).
#ifndef CAMRL_TOOLS_RUN_RUN_PROCESS_H_
#define CAMRL_TOOLS_RUN_RUN_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::cli {

struct ChildOptions {
  // stdout and stderr go to this file (created or appended); "" keeps the parent's.
  std::string log_path;
  bool append_log = false;
  // Sent to the child if the parent (thread) dies first (prctl PR_SET_PDEATHSIG); 0 = none.
  int parent_death_signal = SIGTERM;
};

class ChildProcess {
 public:
  // fork + exec of argv[0] with argv, in a new process group (setpgid). Fails with a
  // one-line status when the log cannot be opened or fork fails; an exec failure shows
  // as exit code 127 with the reason in the log.
  static StatusOr<std::unique_ptr<ChildProcess>> Start(const std::vector<std::string>& argv,
                                                       const ChildOptions& options = {});
  // SIGKILLs the group if the child has not been reaped, then reaps it.
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  // Non-blocking: false once the child has exited (it is reaped then).
  bool running();
  // Blocks up to `timeout`; true when the child has exited.
  bool WaitFor(std::chrono::milliseconds timeout);
  // Sends `sig` to the whole process group (no-op once reaped).
  void Signal(int sig);
  // SIGTERM to the group, up to `grace` to exit, then SIGKILL. Returns once reaped.
  void Stop(std::chrono::milliseconds grace);

  // REQUIRES: !running(). The exit code, or -1 when a signal ended it.
  int exit_code() const { return exit_code_; }
  int term_signal() const { return term_signal_; }
  bool succeeded() const { return reaped_ && exit_code_ == 0; }
  // "exited with status 1", "killed by signal 9 (Killed)", "running".
  std::string DescribeExit() const;

 private:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  void Reaped(int wait_status);

  pid_t pid_;
  bool reaped_ = false;
  int exit_code_ = -1;
  int term_signal_ = 0;
};

// The last `lines` lines of a text file ("" when unreadable), for failure reports.
std::string TailOfFile(const std::string& path, int lines);

// The path of the running executable (/proc/self/exe resolved).
StatusOr<std::string> SelfExecutable();

}  // namespace camrl::cli

#endif  // CAMRL_TOOLS_RUN_RUN_PROCESS_H_
