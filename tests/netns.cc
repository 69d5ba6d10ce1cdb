#include "tests/netns.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <filesystem>

namespace camrl::tests {
namespace {

// Runs argv with stdout+stderr into a pipe; returns (exit status, output). Not for use
// between fork and exec of a multi-threaded parent (allocates).
std::pair<int, std::string> RunCapture(const std::vector<std::string>& argv) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return {-1, "pipe failed"};
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return {-1, "fork failed"};
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string out;
  char buf[512];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

std::string Joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

}  // namespace

std::string NetnsLab::IpTool() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) return p;
  }
  return "/usr/sbin/ip";
}

Status NetnsLab::Run(const std::vector<std::string>& argv) {
  auto [code, out] = RunCapture(argv);
  if (code == 0) return Status::Ok();
  return InternalError("`" + Joined(argv) + "` failed (status " + std::to_string(code) + "): " + out);
}

std::string NetnsLab::CanCreateNamespaces() {
  if (::geteuid() != 0) return "needs root (network namespaces, veth pairs and a bridge); run ctest as root";
  if (::access(IpTool().c_str(), X_OK) != 0) return "the `ip` tool (iproute2) is not installed";
  const std::string probe = "camrl_probe_" + std::to_string(::getpid());
  Status s = Run({IpTool(), "netns", "add", probe});
  if (!s.ok()) return "cannot create a network namespace: " + s.message();
  Run({IpTool(), "netns", "del", probe});
  return "";
}

StatusOr<std::unique_ptr<NetnsLab>> NetnsLab::Create(const std::string& tag, int hosts) {
  if (hosts < 1 || hosts > 8) return InvalidArgumentError("NetnsLab: hosts must be 1..8");
  for (char c : tag) {
    if (!std::islower(static_cast<unsigned char>(c)) && !std::isdigit(static_cast<unsigned char>(c)) && c != '_') {
      return InvalidArgumentError("NetnsLab: tag '" + tag + "' must be [a-z0-9_]");
    }
  }
  static std::atomic<int> counter{0};
  const int k = counter.fetch_add(1);
  const int pid = ::getpid();
  std::unique_ptr<NetnsLab> lab(new NetnsLab());
  lab->prefix_ = std::to_string(100 + (pid / 250 + k) % 100) + "." + std::to_string(pid % 250 + 1);
  const std::string id = std::to_string(pid) + (k ? std::string(1, char('a' + k % 26)) : "");
  lab->bridge_ = "cb" + id;  // interface names: at most 15 characters
  for (int h = 0; h < hosts; ++h) {
    lab->names_.push_back("camrl_" + tag + "_" + id + "_h" + std::to_string(h));
    lab->links_.push_back("cv" + id + "h" + std::to_string(h));
  }
  if (::access("/usr/sbin/iptables", X_OK) == 0) {  // decided before the janitor copies the cleanup
    auto [code, rules] = RunCapture({"/usr/sbin/iptables", "-S", "FORWARD"});
    lab->forward_rule_ = code == 0 && rules.rfind("-P FORWARD DROP", 0) == 0;
  }
  lab->StartJanitor();
  const std::string ip = IpTool();
  auto ok = [&](const std::vector<std::string>& argv) { return Run(argv); };
  CAMRL_RETURN_IF_ERROR(ok({ip, "link", "add", lab->bridge_, "type", "bridge"}));
  CAMRL_RETURN_IF_ERROR(ok({ip, "addr", "add", lab->bridge_address() + "/24", "dev", lab->bridge_}));
  CAMRL_RETURN_IF_ERROR(ok({ip, "link", "set", lab->bridge_, "up"}));
  // Where Docker runs, it loads br_netfilter (bridged frames then pass iptables' FORWARD
  // chain) and sets FORWARD's policy to DROP, which cuts the lab's hosts off from each other.
  // Let frames within this bridge through for the lab's life (the janitor takes it out).
  if (lab->forward_rule_) {
    CAMRL_RETURN_IF_ERROR(ok({"/usr/sbin/iptables", "-I", "FORWARD", "-i", lab->bridge_, "-o", lab->bridge_, "-j", "ACCEPT"}));
  }
  for (int h = 0; h < hosts; ++h) {
    const std::string& ns = lab->names_[h];
    const std::string& link = lab->links_[h];
    CAMRL_RETURN_IF_ERROR(ok({ip, "netns", "add", ns}));
    CAMRL_RETURN_IF_ERROR(ok({ip, "link", "add", link, "type", "veth", "peer", "name", "eth0", "netns", ns}));
    CAMRL_RETURN_IF_ERROR(ok({ip, "link", "set", link, "master", lab->bridge_}));
    CAMRL_RETURN_IF_ERROR(ok({ip, "link", "set", link, "up"}));
    CAMRL_RETURN_IF_ERROR(ok({ip, "-n", ns, "addr", "add", lab->address(h) + "/24", "dev", "eth0"}));
    CAMRL_RETURN_IF_ERROR(ok({ip, "-n", ns, "link", "set", "eth0", "up"}));
    CAMRL_RETURN_IF_ERROR(ok({ip, "-n", ns, "link", "set", "lo", "up"}));
  }
  return lab;
}

std::string NetnsLab::address(int host) const { return "10." + prefix_ + "." + std::to_string(host + 1); }
std::string NetnsLab::bridge_address() const { return "10." + prefix_ + ".254"; }

std::vector<std::string> NetnsLab::Wrap(int host, const std::vector<std::string>& argv,
                                        const std::vector<std::string>& env) const {
  std::vector<std::string> out = {IpTool(), "netns", "exec", ns(host), "/usr/bin/env"};
  out.insert(out.end(), env.begin(), env.end());
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

Status NetnsLab::SetLinkUp(int host, bool up) {
  return Run({IpTool(), "link", "set", link(host), up ? "up" : "down"});
}

std::vector<std::vector<std::string>> NetnsLab::CleanupCommands() const {
  const std::string ip = IpTool();
  std::vector<std::vector<std::string>> cmds;
  for (const auto& l : links_) cmds.push_back({ip, "link", "del", l});  // deletes both ends
  cmds.push_back({ip, "link", "del", bridge_});
  for (const auto& n : names_) cmds.push_back({ip, "netns", "del", n});
  if (forward_rule_) cmds.push_back({"/usr/sbin/iptables", "-D", "FORWARD", "-i", bridge_, "-o", bridge_, "-j", "ACCEPT"});
  return cmds;
}

void NetnsLab::StartJanitor() {
  // Everything the janitor needs is built before fork: after fork in a multi-threaded
  // process only async-signal-safe calls are allowed.
  const auto cmds = CleanupCommands();
  std::vector<std::vector<char*>> argvs;
  for (const auto& c : cmds) {
    std::vector<char*> a;
    for (const auto& s : c) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    argvs.push_back(std::move(a));
  }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return;
  const pid_t pid = ::fork();
  if (pid < 0) return;
  if (pid == 0) {
    ::setsid();  // out of the test's process group: group kills do not reach it
    ::signal(SIGINT, SIG_IGN);
    ::signal(SIGTERM, SIG_IGN);
    ::close(fds[1]);
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      ::dup2(devnull, 0);
      ::dup2(devnull, 1);
      ::dup2(devnull, 2);
    }
    char c = 0;
    ssize_t n;
    while ((n = ::read(fds[0], &c, 1)) < 0 && errno == EINTR) {
    }
    if (n == 1 && c == 'd') ::_exit(0);  // the owner cleaned up
    for (auto& a : argvs) {
      const pid_t p = ::fork();
      if (p == 0) {
        ::execv(a[0], a.data());
        ::_exit(127);
      }
      int st;
      if (p > 0) ::waitpid(p, &st, 0);
    }
    ::_exit(0);
  }
  ::close(fds[0]);
  janitor_ = pid;
  janitor_fd_ = fds[1];
}

void NetnsLab::Cleanup() {
  if (cleaned_) return;
  cleaned_ = true;
  for (const auto& c : CleanupCommands()) RunCapture(c);  // best effort: some may not exist
  if (janitor_fd_ >= 0) {
    const char done = 'd';
    (void)!::write(janitor_fd_, &done, 1);
    ::close(janitor_fd_);
  }
  if (janitor_ > 0) {
    int st;
    ::waitpid(janitor_, &st, 0);
  }
}

NetnsLab::~NetnsLab() { Cleanup(); }

}  // namespace camrl::tests
