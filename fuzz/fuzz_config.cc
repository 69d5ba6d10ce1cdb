// Fuzz target: the experiment config parser (common/config, protobuf text format).
#include <string>

#include "common/config/config.h"
#include "fuzz/fuzz_targets.h"

namespace camrl::fuzz {

Status FuzzConfig(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  StatusOr<ExperimentConfig> unvalidated = config::ParseConfig(text, "fuzz.pbtxt");
  if (!unvalidated.ok()) {
    CAMRL_CHECK(!unvalidated.status().message().empty());
    return unvalidated.status();
  }
  const ExperimentConfig& c = *unvalidated;
  // What every role derives from an accepted config must be computable without surprises.
  for (int p : config::TrainPersons(c)) CAMRL_CHECK(p >= 1 && p <= 15);
  for (int p : config::TestPersons(c)) CAMRL_CHECK(p >= 1 && p <= 15);
  // A validation person is never also a train or test person.
  for (int p : config::ValPersons(c)) {
    CAMRL_CHECK(p >= 1 && p <= 15);
    for (int q : config::TrainPersons(c)) CAMRL_CHECK(p != q);
    for (int q : config::TestPersons(c)) CAMRL_CHECK(p != q);
  }
  CAMRL_CHECK(config::NumActions(c) >= 0 && config::ActionDim(c) >= 0);
  CAMRL_CHECK(config::Validate(c, /*require_data=*/false).ok());
  // The run directory stores ToText(config); reading it back must give the same config.
  StatusOr<ExperimentConfig> again = config::ParseConfig(config::ToText(c), "round-trip");
  CAMRL_CHECK(again.ok());
  CAMRL_CHECK(config::ToText(*again) == config::ToText(c));  // text, so NaN equals NaN
  return Status::Ok();
}

}  // namespace camrl::fuzz

CAMRL_FUZZ_MAIN(FuzzConfig)
