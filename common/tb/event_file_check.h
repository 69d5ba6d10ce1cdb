// Test support: reads TensorBoard event files back down to the protobuf wire and compares
// their scalars with the CSV records they mirror (a run's metrics.csv and services.csv), so
// tests can pin what TensorBoard will be shown: every CSV value present as a scalar (zeros
// included: a scalar's presence is the presence of field 2 on the wire) and one value per
// tag and step.
#ifndef CAMRL_COMMON_TB_EVENT_FILE_CHECK_H_
#define CAMRL_COMMON_TB_EVENT_FILE_CHECK_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::tb {

// One Summary.Value as it is on the wire: whether field 2 (simple_value, fixed32) is there.
struct WireValue {
  std::string tag;
  bool has_simple_value = false;
  float simple_value = 0;
};
struct WireEvent {
  std::int64_t step = 0;
  bool has_file_version = false;
  bool has_summary = false;
  bool session_start = false;  // a SessionLog (field 7) with status START
  std::vector<WireValue> values;
};
// Decodes a serialized Event by hand (tags, wire types and lengths; no generated code), so
// that what is checked is the bytes, not what a parser makes of them. DataLoss when the
// bytes are not a well-formed message.
StatusOr<WireEvent> DecodeEventWire(const std::string& bytes);

struct EventScalar {
  std::int64_t step = 0;
  std::string tag;
  float value = 0;
};
// Every scalar of every events.out.tfevents.* file directly in `dir` (files in name order,
// records in file order) that TensorBoard keeps: as it does, a SessionLog START after the
// first drops the values before it at its step and after (a restarted writer's orphans).
// Each record's TFRecord framing and checksums are verified (ParseRecords), and the record
// is read both with the generated Event and with DecodeEventWire. DataLoss, naming the
// file, record and tag, when the two disagree or a summary value has no simple_value on the
// wire; NotFound when `dir` has no event file.
StatusOr<std::vector<EventScalar>> ReadEventScalars(const std::string& dir);

// A value a CSV record says was written: its tag, its step when the CSV has one, and the
// number as the CSV printed it.
struct ExpectedScalar {
  std::string tag;
  std::optional<std::int64_t> step;
  std::string text;
};
// metrics.csv (learner/run_dir.h): one value per non-empty cell of the columns the learner
// writes to TensorBoard, at the row's update. A row that goes back to an update before, or
// repeats the previous row's, starts a restarted learner's life (MetricsCsv::StartLife):
// the earlier values at its update and after are dropped, as TensorBoard drops them. Not
// so an evaluation row repeating the update of a row without one: that is how files
// written before evaluations shared their interval's row look, and its values stay (two
// at one step, which CompareScalars reports).
StatusOr<std::vector<ExpectedScalar>> ExpectedFromMetricsCsv(const std::string& path);
// services.csv (tools/run/run_services_log.h): one value per row, tag <service>/<key>, no step.
StatusOr<std::vector<ExpectedScalar>> ExpectedFromServicesCsv(const std::string& path);

// Whether `value` (a float32 from an event) is the number `text` printed, to the digits
// printed: within half a unit of its last decimal, or for integer text 5e-6 relative (the
// %.6g and %.9g formats), and exactly for zero; plus float32 rounding.
bool SameValue(const std::string& text, float value);

// Every difference between `want` and `got`, one line each (empty when they agree): a tag
// of one missing from the other, a different number of values, a value or step that
// differs (compared in order, tag by tag), a tag with two values at one step.
std::vector<std::string> CompareScalars(const std::vector<ExpectedScalar>& want,
                                        const std::vector<EventScalar>& got);

}  // namespace camrl::tb

#endif  // CAMRL_COMMON_TB_EVENT_FILE_CHECK_H_
