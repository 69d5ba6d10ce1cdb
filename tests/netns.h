// A throw-away "cluster of hosts" for the multi-host tests: N Linux network namespaces, each
// with one veth link ("eth0" inside) plugged into a bridge in the root namespace. The bridge
// has an address too, so the test process itself (in the root namespace) can join the DDS
// domain as one more host and watch the stats topic.
//
//   root ns:  bridge cb<pid><k>  10.S.T.254/24
//               |-- veth cv<pid><k>h0  <->  ns "camrl_<tag>_<pid>_h0": eth0 10.S.T.1/24
//               |-- veth cv<pid><k>h1  <->  ns "..._h1": eth0 10.S.T.2/24 ...
//
// Cleanup: the destructor deletes every veth, the bridge and the namespaces. Because a test
// can also die by a signal or SIGKILL (ctest timeout), Create() also forks a janitor
// process in its own session that holds the read end of a pipe; when the test process
// exits for any reason the pipe closes and the janitor removes whatever is left. Names carry
// the pid, so concurrent runs never collide.
//
// Needs root (CAP_NET_ADMIN and CAP_SYS_ADMIN for `ip netns`): see CanCreateNamespaces().
#ifndef CAMRL_TESTS_NETNS_H_
#define CAMRL_TESTS_NETNS_H_

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::tests {

class NetnsLab {
 public:
  // Creates the bridge and `hosts` namespaces (1..8). `tag`: a short [a-z0-9_] word.
  static StatusOr<std::unique_ptr<NetnsLab>> Create(const std::string& tag, int hosts);
  ~NetnsLab();
  NetnsLab(const NetnsLab&) = delete;
  NetnsLab& operator=(const NetnsLab&) = delete;

  // "" when this process can create namespaces, veths and bridges; else why not (for a
  // visible GTEST_SKIP). Probes by creating and deleting a namespace.
  static std::string CanCreateNamespaces();

  int hosts() const { return static_cast<int>(names_.size()); }
  const std::string& ns(int host) const { return names_.at(host); }
  std::string address(int host) const;   // 10.S.T.(host+1)
  std::string bridge_address() const;    // 10.S.T.254
  const std::string& bridge() const { return bridge_; }
  // The root-namespace end of host's veth: taking it down cuts that host off.
  const std::string& link(int host) const { return links_.at(host); }

  // argv that runs `argv` inside host's namespace with `env` ("K=V") added:
  // ip netns exec NS env K=V ... argv...   (exec all the way down: same pid).
  std::vector<std::string> Wrap(int host, const std::vector<std::string>& argv,
                                const std::vector<std::string>& env = {}) const;

  // ip link set <link(host)> down|up.
  Status SetLinkUp(int host, bool up);

  // Runs argv (argv[0] a full path), waits; error status with its output when it fails.
  static Status Run(const std::vector<std::string>& argv);
  // The full path of the `ip` tool.
  static std::string IpTool();

 private:
  NetnsLab() = default;
  void Cleanup();
  std::vector<std::vector<std::string>> CleanupCommands() const;
  void StartJanitor();

  std::string prefix_;  // octets "S.T" of 10.S.T.0/24
  std::string bridge_;
  bool forward_rule_ = false;  // an iptables FORWARD ACCEPT for the bridge, taken out at cleanup
  std::vector<std::string> names_, links_;
  pid_t janitor_ = -1;
  int janitor_fd_ = -1;  // write end of the janitor's pipe
  bool cleaned_ = false;
};

}  // namespace camrl::tests

#endif  // CAMRL_TESTS_NETNS_H_
