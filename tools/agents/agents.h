#ifndef CAMRL_TOOLS_AGENTS_AGENTS_H_
#define CAMRL_TOOLS_AGENTS_AGENTS_H_

// The agents `camrl eval`, `render`, `control` and the Python module can name: the
// simulator's own ("stay", "oracle") and the learned ones ("dqn", "ddpg",
// "pose-regression", "onnx"), with the checkpoint inspector that tells which agent and env a
// --checkpoint or --model holds. It sits above env and the learner because it needs both.

#include "common/env/agent.h"

namespace camrl::agents {

void AddAllAgents(env::AgentRegistry* registry);

}  // namespace camrl::agents

#endif  // CAMRL_TOOLS_AGENTS_AGENTS_H_
