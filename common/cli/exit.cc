#include <cstdio>

#include "common/cli/commands.h"

namespace camrl::cli {

void ExitOnError(const std::string& command, const Status& status) {
  if (status.ok()) return;
  std::fprintf(stderr, "camrl %s: %s\n", command.c_str(), status.ToString().c_str());
  throw ExitRequest{1};
}

}  // namespace camrl::cli
