#include "tools/monitor/monitor_terminal.h"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <thread>

namespace camrl::monitor {

MonitorTerminal::MonitorTerminal(bool interactive) {
  tty_ = interactive && ::isatty(STDOUT_FILENO) == 1;
  if (tty_ && ::isatty(STDIN_FILENO) == 1 && ::tcgetattr(STDIN_FILENO, &saved_) == 0) {
    termios raw = saved_;
    raw.c_lflag &= ~(ICANON | ECHO);  // keys arrive one by one, unechoed; ISIG kept: Ctrl-C works
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    stdin_raw_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  if (tty_) {
    std::fputs("\033[?25l\033[2J", stdout);  // hide the cursor, clear once
    std::fflush(stdout);
  }
}

MonitorTerminal::~MonitorTerminal() {
  if (tty_) {
    std::fputs("\033[?25h", stdout);  // cursor back; the last frame stays on screen
    std::fflush(stdout);
  }
  if (stdin_raw_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
}

void MonitorTerminal::Draw(const std::string& frame) {
  if (tty_) {
    // Erase to the end of each line too, so a shorter line leaves nothing behind.
    std::string out = "\033[H";
    std::size_t at = 0;
    while (at < frame.size()) {
      const std::size_t nl = frame.find('\n', at);
      const std::size_t end = nl == std::string::npos ? frame.size() : nl;
      out.append(frame, at, end - at);
      out += "\033[K\n";
      at = end + 1;
    }
    out += "\033[J";
    std::fputs(out.c_str(), stdout);
  } else {
    if (frames_ > 0) std::fputc('\n', stdout);
    std::fputs(frame.c_str(), stdout);
  }
  std::fflush(stdout);
  ++frames_;
}

bool MonitorTerminal::WaitForQuitKey(std::chrono::milliseconds timeout) {
  if (!stdin_raw_) {
    std::this_thread::sleep_for(timeout);
    return false;
  }
  pollfd p{STDIN_FILENO, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r <= 0) return false;  // timeout, or EINTR from a signal: the caller checks its stop flag
  char c[16];
  const ssize_t n = ::read(STDIN_FILENO, c, sizeof(c));
  if (n == 0) return true;  // EOF
  for (ssize_t i = 0; i < n; ++i) {
    if (c[i] == 'q' || c[i] == 'Q' || c[i] == 4) return true;
  }
  return false;
}

}  // namespace camrl::monitor
