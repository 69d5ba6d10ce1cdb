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

#include <string>

namespace camrl::transport {

// Idempotent. Returns the CYCLONEDDS_URI in effect ("" = Cyclone defaults).
std::string ConfigureDdsEnvironment();

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_DDS_CONFIG_H_
