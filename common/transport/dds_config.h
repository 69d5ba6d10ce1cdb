// Where Cyclone DDS gets its configuration. Called by Participant::Create before the first
// participant; callable directly (e.g. by `camrl run` before spawning children, so they
// inherit the environment).
//
// If CYCLONEDDS_URI is set it is left alone. Otherwise the first existing file of
//   $CAMRL_DDS_CONFIG,
//   <dir of /proc/self/exe>/../../deploy/cyclonedds.xml   (build tree: build/bin/camrl),
//   <dir of /proc/self/exe>/../share/camrl/cyclonedds.xml (installed),
//   $CAMRL_SOURCE_DIR/deploy/cyclonedds.xml, <source dir at build time>/deploy/cyclonedds.xml
// becomes CYCLONEDDS_URI=file://<path>. If none exists Cyclone's defaults apply (slower).
// CAMRL_DDS_RCVBUF (used by the XML for the socket receive buffer minimum) is set, when
// unset, to min(4 MiB, net.core.rmem_max), because a minimum above rmem_max makes
// participant creation fail.
#ifndef CAMRL_COMMON_TRANSPORT_DDS_CONFIG_H_
#define CAMRL_COMMON_TRANSPORT_DDS_CONFIG_H_

#include <optional>
#include <string>

#include "common/status.h"

namespace camrl::transport {

// Idempotent. Returns the CYCLONEDDS_URI in effect ("" = Cyclone defaults).
std::string ConfigureDdsEnvironment();

// DDS Security (authentication, access control, encryption) of every participant this
// process creates. Off unless CAMRL_DDS_SECURITY_DIR names a directory written by
// deploy/security/gen.sh (set directly, or by EnableDdsSecurity from the experiment
// config's `security` block; children started afterwards inherit it).
//   role: CAMRL_DDS_SECURITY_ROLE if set, else picked from the subcommand this process runs
//   (`camrl replay|learner|actor` -> that role), else "operator" (`camrl run`, benchmarks,
//   test monitors). The participant then loads <dir>/ca.pem, <role>_cert.pem,
//   <role>_key.pem, governance.p7s and permissions_<role>.p7s.
struct DdsSecurity {
  std::string dir;
  std::string role;
};
// nullopt when security is off.
std::optional<DdsSecurity> DdsSecurityInEffect();
// Turns security on for this process and its future children (sets CAMRL_DDS_SECURITY_DIR).
void EnableDdsSecurity(const std::string& dir);
// OK when every file `security` needs exists; else one line naming the missing file and
// the gen.sh command that writes it.
Status CheckDdsSecurityFiles(const DdsSecurity& security, const std::string& experiment);

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_DDS_CONFIG_H_
