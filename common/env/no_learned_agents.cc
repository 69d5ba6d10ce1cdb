// The default definition of the learned-agent hook (common/env/agent.h): linked into
// `camrl` only when no component defines the CMake target camrl_learned_agents.
#include "common/env/agent.h"

namespace camrl::env {

void AddLearnedAgents(AgentRegistry* /*registry*/) {}

}  // namespace camrl::env
