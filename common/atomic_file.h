// Files that are either whole or absent: checkpoints and exported models are written to a
// temporary file beside the target, flushed to disk, renamed over it and the directory
// synced, so a crash or a full disk never leaves a half-written file under the real name.
#ifndef CAMRL_COMMON_ATOMIC_FILE_H_
#define CAMRL_COMMON_ATOMIC_FILE_H_

#include <string>
#include <string_view>

#include "common/status.h"

namespace camrl {

// Errors name `path` and what failed: "<path>: cannot write: <reason>" when the temporary
// file cannot be created (a missing directory, no permission), ResourceExhausted when a
// write fails (a full disk), Internal for fsync, close or rename. The temporary file is
// removed on every error.
Status WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace camrl

#endif  // CAMRL_COMMON_ATOMIC_FILE_H_
