// Loading and validating an experiment configuration (idl/config.proto), the one place a
// config file is parsed. Every process parses it once at start-up and passes the message
// (or parts of it) down.
#ifndef CAMRL_COMMON_CONFIG_CONFIG_H_
#define CAMRL_COMMON_CONFIG_CONFIG_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::config {

// Reads `path` (protobuf text format), then Validate()s it. Syntax errors and unknown
// fields come back as "FILE:LINE:COL: message"; semantic errors as "FILE: field: problem".
StatusOr<ExperimentConfig> LoadConfig(const std::string& path);

// The same for text already in memory; `name` is used in messages instead of a path.
StatusOr<ExperimentConfig> ParseConfig(const std::string& text, const std::string& name);

// Parses `path` without Validate(), for callers that apply command-line overrides (e.g.
// --data, --domain) first and validate afterwards. Same error format as LoadConfig.
StatusOr<ExperimentConfig> LoadConfigUnvalidated(const std::string& path);

// Checks ranges and combinations: unknown enum-like strings (env.kind, env.reward,
// learner.algorithm, ...), algorithm vs env kind (ddpg needs ccs-cont and vice versa),
// capacity < min_size_to_sample, samples_per_insert settings whose error buffer cannot
// hold one chunk of inserts or one batch of samples (the rate limiter would deadlock),
// overlapping train/val/test persons, a bad experiment name. The message names the field:
// "replay.capacity: 100 is smaller than replay.min_size_to_sample 500".
// require_data = false skips the "data.dir or data.synthetic" requirement, for roles that
// never read images (the replay).
Status Validate(const ExperimentConfig& config, bool require_data = true);

// Text format of `config` (for writing the config used into a run directory).
std::string ToText(const ExperimentConfig& config);

// data.train_persons / data.test_persons with the defaults applied: 1..10 less
// data.val_persons, and 11..15.
std::vector<int> TrainPersons(const ExperimentConfig& config);
std::vector<int> TestPersons(const ExperimentConfig& config);
// data.val_persons: empty when there is no validation split (selection on train).
std::vector<int> ValPersons(const ExperimentConfig& config);

// Number of discrete actions of env.kind (5 dcs, 7 ccs), 0 for continuous (ccs-cont).
int NumActions(const ExperimentConfig& config);
// 0 for discrete kinds, 3 for ccs-cont.
int ActionDim(const ExperimentConfig& config);

}  // namespace camrl::config

#endif  // CAMRL_COMMON_CONFIG_CONFIG_H_
