// The paper's figures from camrl's runs: error during training per reward (Fig. 2), mean Q
// and episode reward during training (Figs. 3-4) drawn from each run's metrics.csv, and the
// control sequences (Figs. 5-7) drawn by `camrl render` from the best checkpoints.
#ifndef CAMRL_TOOLS_REPORT_FIGURES_H_
#define CAMRL_TOOLS_REPORT_FIGURES_H_

#include <string>
#include <vector>

#include "tools/report/catalog.h"
#include "tools/report/runner.h"
#include "common/status.h"

namespace camrl::report {

// Writes the figures that `table`'s finished runs allow into `figures_dir` and returns the
// Markdown lines that list them (what is missing is said, not skipped silently).
StatusOr<std::string> WriteFigures(const Table& table, const RunnerOptions& options,
                                   const std::string& figures_dir, const std::string& link_prefix);

}  // namespace camrl::report

#endif  // CAMRL_TOOLS_REPORT_FIGURES_H_
