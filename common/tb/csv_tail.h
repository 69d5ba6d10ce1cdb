// The last value of a column of a run record (metrics.csv, services.csv), so a resumed
// process can continue the record's clock instead of starting it again at 0.
#ifndef CAMRL_COMMON_TB_CSV_TAIL_H_
#define CAMRL_COMMON_TB_CSV_TAIL_H_

#include <optional>
#include <string>

namespace camrl::tb {

// The number in column `column` (found by name in the first line, the header) of the last
// complete line (one ending in '\n'; a line torn by a crash is skipped) of the CSV file at
// `path`. nullopt when the file is missing or empty, has no such column, or has no data line
// whose field there is a number. Reads the header and at most the last 64 KiB.
std::optional<double> LastCsvNumber(const std::string& path, const std::string& column);

}  // namespace camrl::tb

#endif  // CAMRL_COMMON_TB_CSV_TAIL_H_
