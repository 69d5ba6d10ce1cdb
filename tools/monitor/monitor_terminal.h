// The terminal side of `camrl monitor`, without curses: works over plain ssh.
//
// On a TTY: the cursor is hidden, each frame is drawn from the top-left corner ("\033[H")
// and the rest of the screen cleared ("\033[J"), and stdin is switched to non-canonical,
// no-echo mode so a single 'q' quits. The destructor restores the cursor and the saved
// terminal modes on every exit path (return, error, Ctrl-C through the stop flag).
// Not a TTY (a pipe, a log): frames are printed one after another as plain blocks,
// separated by a blank line, and stdin is left alone.
#ifndef CAMRL_TOOLS_MONITOR_MONITOR_TERMINAL_H_
#define CAMRL_TOOLS_MONITOR_MONITOR_TERMINAL_H_

#include <termios.h>

#include <chrono>
#include <string>

namespace camrl::monitor {

class MonitorTerminal {
 public:
  // `interactive`: take over the screen when stdout is a TTY (false: always plain).
  explicit MonitorTerminal(bool interactive);
  ~MonitorTerminal();
  MonitorTerminal(const MonitorTerminal&) = delete;
  MonitorTerminal& operator=(const MonitorTerminal&) = delete;

  bool tty() const { return tty_; }
  // Draws one frame (lines ending in '\n').
  void Draw(const std::string& frame);
  // Waits up to `timeout` for a key on stdin; true when it was 'q', 'Q' or Ctrl-D/EOF on a
  // terminal. Without a terminal on stdin, just sleeps.
  bool WaitForQuitKey(std::chrono::milliseconds timeout);

 private:
  bool tty_ = false;          // stdout is a terminal we draw on
  bool stdin_raw_ = false;    // stdin's modes were changed and must be restored
  termios saved_{};
  int frames_ = 0;
};

}  // namespace camrl::monitor

#endif  // CAMRL_TOOLS_MONITOR_MONITOR_TERMINAL_H_
