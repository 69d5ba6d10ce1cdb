#include "common/config/config.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cctype>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace camrl::config {
namespace {

// Collects the first parse error as "name:line:col: message" (protobuf counts from 0).
class ErrorCollector : public google::protobuf::io::ErrorCollector {
 public:
  explicit ErrorCollector(std::string name) : name_(std::move(name)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    if (first_.empty()) first_ = Where(line, column) + message;
  }
  void AddWarning(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {}
  const std::string& first() const { return first_; }

 private:
  std::string Where(int line, int column) const {
    return name_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": ";
  }
  std::string name_;
  std::string first_;
};

Status Field(const std::string& field, const std::string& problem) {
  return InvalidArgumentError(field + ": " + problem);
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool OneOf(const std::string& v, std::initializer_list<const char*> options) {
  for (const char* o : options) {
    if (v == o) return true;
  }
  return false;
}

std::string List(std::initializer_list<const char*> options) {
  std::string out;
  for (const char* o : options) out += (out.empty() ? "" : ", ") + std::string(o);
  return out;
}

Status CheckChoice(const std::string& field, const std::string& value, std::initializer_list<const char*> options) {
  if (OneOf(value, options)) return Status::Ok();
  return Field(field, "unknown value '" + value + "' (expected one of: " + List(options) + ")");
}

Status CheckRange(const std::string& field, double v, double lo, double hi, bool lo_open = false) {
  if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo)) {
    return Field(field, Num(v) + " is outside " + (lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) + "]");
  }
  return Status::Ok();
}

// env.randomise: the ranges idl/config.proto documents (camrl_env checks the same when it
// builds a simulator; here a config is refused before any role starts).
Status ValidateRandomisation(const ExperimentConfig& c) {
  if (!c.env().has_randomise()) return Status::Ok();
  const CcsRandomisation& r = c.env().randomise();
  if (c.env().kind() == "dcs") {
    return Field("env.randomise", "randomises the camera simulators' frames, only for env.kind ccs or ccs-cont (got 'dcs')");
  }
  CAMRL_RETURN_IF_ERROR(CheckRange("env.randomise.background_prob", r.background_prob(), 0, 1));
  if (r.face_width_min() != 0 || r.face_width_max() != 0) {
    CAMRL_RETURN_IF_ERROR(CheckRange("env.randomise.face_width_min", r.face_width_min(), 16, 200));
    CAMRL_RETURN_IF_ERROR(CheckRange("env.randomise.face_width_max", r.face_width_max(), r.face_width_min(), 200));
  }
  CAMRL_RETURN_IF_ERROR(CheckRange("env.randomise.brightness", r.brightness(), 0, 100));
  CAMRL_RETURN_IF_ERROR(CheckRange("env.randomise.contrast", r.contrast(), 0, 0.9));
  CAMRL_RETURN_IF_ERROR(CheckRange("env.randomise.colour", r.colour(), 0, 0.5));
  CAMRL_RETURN_IF_ERROR(CheckRange("env.randomise.shake_px", r.shake_px(), 0, 20));
  return Status::Ok();
}

Status CheckPersons(const std::string& field, const std::vector<int>& persons) {
  std::set<int> seen;
  for (int p : persons) {
    if (p < 1 || p > 15) return Field(field, "person " + std::to_string(p) + " is outside 1..15");
    if (!seen.insert(p).second) return Field(field, "person " + std::to_string(p) + " is listed twice");
  }
  return Status::Ok();
}

// "1, 2, 5".
std::string ListPersons(const std::vector<int>& persons) {
  std::string out;
  for (int p : persons) out += (out.empty() ? "" : ", ") + std::to_string(p);
  return out;
}

// The persons of `field` that are also in `other_field`, all of them named.
Status CheckDisjoint(const std::string& field, const std::vector<int>& persons, const std::string& other_field,
                     const std::vector<int>& other) {
  const std::set<int> theirs(other.begin(), other.end());
  std::vector<int> both;
  for (int p : persons) {
    if (theirs.count(p) != 0) both.push_back(p);
  }
  if (both.empty()) return Status::Ok();
  std::sort(both.begin(), both.end());
  return Field(field, std::string(both.size() == 1 ? "person " : "persons ") + ListPersons(both) +
                          (both.size() == 1 ? " is" : " are") + " also in " + other_field);
}

Status CheckGenerated(const std::string& field, const std::vector<int>& persons, std::uint32_t generated) {
  for (int p : persons) {
    if (p > static_cast<int>(generated)) {
      return Field(field, "person " + std::to_string(p) + " exceeds data.synthetic_persons " + std::to_string(generated));
    }
  }
  return Status::Ok();
}

Status ValidateReplay(const ExperimentConfig& c) {
  const ReplayConfig& r = c.replay();
  if (r.capacity() < 1) return Field("replay.capacity", "must be >= 1");
  if (r.capacity() < r.min_size_to_sample()) {
    return Field("replay.capacity", std::to_string(r.capacity()) + " is smaller than replay.min_size_to_sample " +
                                        std::to_string(r.min_size_to_sample()) + " (sampling could never start)");
  }
  if (r.min_size_to_sample() < 1) return Field("replay.min_size_to_sample", "must be >= 1");
  if (r.chunk_length() < 1 || r.chunk_length() > 1000) {
    return Field("replay.chunk_length", std::to_string(r.chunk_length()) + " is outside 1..1000");
  }
  if (r.capacity() < r.chunk_length()) {
    return Field("replay.capacity", "smaller than one chunk (replay.chunk_length " + std::to_string(r.chunk_length()) + ")");
  }
  CAMRL_RETURN_IF_ERROR(CheckRange("replay.samples_per_insert", r.samples_per_insert(), 0, 1e6));
  if (r.samples_per_insert() > 0) {
    // The limiter lets inserts run ahead of samples and samples run ahead of inserts by at
    // most error_buffer (in sampled transitions). A whole chunk must fit on one side and a
    // whole batch on the other, or each waits for the other forever (Reverb's rule).
    const double chunk = r.samples_per_insert() * r.chunk_length();
    const double batch = c.learner().batch();
    const double need = std::max(chunk, batch);
    if (!std::isfinite(r.error_buffer()) || r.error_buffer() < need) {
      return Field("replay.error_buffer",
                   Num(r.error_buffer()) + " is too small for samples_per_insert " + Num(r.samples_per_insert()) +
                       ": it must be >= max(samples_per_insert x chunk_length = " + Num(chunk) +
                       ", learner.batch = " + Num(batch) + ") or inserts and samples can block each other forever");
    }
  }
  CAMRL_RETURN_IF_ERROR(CheckRange("replay.stats_every_s", r.stats_every_s(), 0, 3600, true));
  return Status::Ok();
}

Status ValidateLearner(const ExperimentConfig& c) {
  const LearnerConfig& l = c.learner();
  CAMRL_RETURN_IF_ERROR(CheckChoice("learner.algorithm", l.algorithm(), {"ddqn", "ddpg"}));
  const bool continuous = c.env().kind() == "ccs-cont";
  if (l.algorithm() == "ddpg" && !continuous) {
    return Field("learner.algorithm", "ddpg needs env.kind ccs-cont (got '" + c.env().kind() + "')");
  }
  if (l.algorithm() == "ddqn" && continuous) {
    return Field("learner.algorithm", "ddqn needs a discrete env.kind (dcs or ccs), not ccs-cont");
  }
  if (l.batch() < 1 || l.batch() > 4096) return Field("learner.batch", std::to_string(l.batch()) + " is outside 1..4096");
  if (l.batch() > c.replay().min_size_to_sample()) {
    return Field("learner.batch", std::to_string(l.batch()) + " is larger than replay.min_size_to_sample " +
                                      std::to_string(c.replay().min_size_to_sample()));
  }
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.gamma", l.gamma(), 0, 0.9999));
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.lr", l.lr(), 0, 10, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.critic_lr", l.critic_lr(), 0, 10, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.tau", l.tau(), 0, 1, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.huber_delta", l.huber_delta(), 0, 1e6, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.dropout", l.dropout(), 0, 0.95));
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.grad_clip", l.grad_clip(), 0, 1e9));
  if (l.total_updates() < 1) return Field("learner.total_updates", "must be >= 1");
  if (l.publish_weights_every() < 1) return Field("learner.publish_weights_every", "must be >= 1");
  if (l.eval_episodes() < 1) return Field("learner.eval_episodes", "must be >= 1");
  if (l.threads() > 256) {
    return Field("learner.threads", std::to_string(l.threads()) + " is outside 0..256 (0 = auto)");
  }
  if (l.requests_in_flight() < 1 || l.requests_in_flight() > 64) {
    return Field("learner.requests_in_flight", std::to_string(l.requests_in_flight()) + " is outside 1..64");
  }
  CAMRL_RETURN_IF_ERROR(CheckChoice("learner.activation", l.activation(), {"elu", "relu"}));
  CAMRL_RETURN_IF_ERROR(
      CheckChoice("learner.regularisation", l.regularisation(), {"batchnorm", "none", "dropout", "batchnorm+dropout"}));
  CAMRL_RETURN_IF_ERROR(CheckChoice("learner.optimizer", l.optimizer(), {"rmsprop", "adam"}));
  if (l.actor_trains_trunk() && l.algorithm() != "ddpg")
    return Field("learner.actor_trains_trunk",
                 "is about the DDPG actor-critic's shared trunk, only for algorithm ddpg (got '" +
                     l.algorithm() + "')");
  if (l.critic_steps_first() && l.algorithm() != "ddpg")
    return Field("learner.critic_steps_first",
                 "is the order of the DDPG critic and actor steps, only for algorithm ddpg (got '" +
                     l.algorithm() + "')");
  if (l.critic_half_mse() && l.algorithm() != "ddpg")
    return Field("learner.critic_half_mse",
                 "is the DDPG critic's loss, only for algorithm ddpg (got '" + l.algorithm() + "')");
  // Improvements beyond the paper (fields 30-40).
  if (l.actor_warmup_updates() > 0 && l.algorithm() != "ddpg")
    return Field("learner.actor_warmup_updates",
                 "delays the DDPG actor's steps, only for algorithm ddpg (got '" + l.algorithm() + "')");
  if (l.actor_warmup_updates() >= l.total_updates())
    return Field("learner.actor_warmup_updates",
                 std::to_string(l.actor_warmup_updates()) + " leaves the actor no update: it must be below "
                 "learner.total_updates (" + std::to_string(l.total_updates()) + ")");
  if (l.dueling() && l.algorithm() != "ddqn")
    return Field("learner.dueling", "is a Q-network head, only for algorithm ddqn (got '" + l.algorithm() + "')");
  if (l.td3() && l.algorithm() != "ddpg")
    return Field("learner.td3", "is a DDPG variant, only for algorithm ddpg (got '" + l.algorithm() + "')");
  if (!(l.td3_target_noise() >= 0.f) || !std::isfinite(l.td3_target_noise()))
    return Field("learner.td3_target_noise", "must be a finite number >= 0");
  if (!(l.td3_noise_clip() >= 0.f) || !std::isfinite(l.td3_noise_clip()))
    return Field("learner.td3_noise_clip", "must be a finite number >= 0");
  if (l.td3_policy_delay() < 1) return Field("learner.td3_policy_delay", "must be >= 1");
  if (!(l.actor_preact_penalty() >= 0.f) || !std::isfinite(l.actor_preact_penalty()))
    return Field("learner.actor_preact_penalty", "must be a finite number >= 0");
  if (l.actor_preact_penalty() > 0.f && l.algorithm() != "ddpg")
    return Field("learner.actor_preact_penalty",
                 "acts on the DDPG actor, only for algorithm ddpg (got '" + l.algorithm() + "')");
  CAMRL_RETURN_IF_ERROR(CheckRange("learner.eval_ema_tau", l.eval_ema_tau(), 0, 1));
  if (l.eval_ema_tau() > 0.f && l.eval_target())
    return Field("learner.eval_ema_tau",
                 "and learner.eval_target both name the network to evaluate; set only one");
  CAMRL_RETURN_IF_ERROR(CheckChoice("learner.augment", l.augment(), {"", "shift"}));
  if (l.augment_pad() < 1 || l.augment_pad() > 16)
    return Field("learner.augment_pad", std::to_string(l.augment_pad()) + " is outside 1..16 pixels");
  return Status::Ok();
}

Status ValidateActor(const ExperimentConfig& c) {
  const ActorConfig& a = c.actor();
  if (a.num_envs() < 1 || a.num_envs() > 1024) return Field("actor.num_envs", std::to_string(a.num_envs()) + " is outside 1..1024");
  CAMRL_RETURN_IF_ERROR(CheckRange("actor.epsilon_start", a.epsilon_start(), 0, 1));
  CAMRL_RETURN_IF_ERROR(CheckRange("actor.epsilon_end", a.epsilon_end(), 0, 1));
  CAMRL_RETURN_IF_ERROR(CheckRange("actor.apex_base", a.apex_base(), 0, 1, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("actor.apex_alpha", a.apex_alpha(), 0, 100));
  CAMRL_RETURN_IF_ERROR(CheckRange("actor.noise_start", a.noise_start(), 0, 10));
  CAMRL_RETURN_IF_ERROR(CheckRange("actor.noise_end", a.noise_end(), 0, 10));
  if (a.weights_poll_every() < 1) return Field("actor.weights_poll_every", "must be >= 1");
  if (a.apex_noise()) {
    if (c.env().kind() != "ccs-cont")
      return Field("actor.apex_noise",
                   "is DDPG's per-actor action noise, only for env.kind ccs-cont (got '" + c.env().kind() +
                       "'); DDQN's is actor.apex_epsilon");
    CAMRL_RETURN_IF_ERROR(CheckRange("actor.apex_noise_max", a.apex_noise_max(), 0, 2, true));
    if (a.apex_noise_max() < a.noise_end())
      return Field("actor.apex_noise_max", Num(a.apex_noise_max()) + " is below actor.noise_end " +
                                               Num(a.noise_end()) +
                                               ", the sigma of the last actor");
  }
  if (!a.clip_noisy_action() && c.env().kind() != "ccs-cont")
    return Field("actor.clip_noisy_action",
                 "false is about DDPG's continuous action noise, only for env.kind ccs-cont (got '" +
                     c.env().kind() + "')");
  return Status::Ok();
}

// run.lockstep holds only when every stage hands over one step at a time: one actor with
// one env, chunks of one step, one update per insert with no slack, every update
// published and polled. Names each setting that differs, so one edit fixes them all.
Status ValidateLockstep(const ExperimentConfig& c) {
  const double batch = c.learner().batch();
  std::vector<std::string> wrong;
  auto need = [&](bool ok, const std::string& field, const std::string& want, const std::string& got) {
    if (!ok) wrong.push_back(field + " " + want + " (it is " + got + ")");
  };
  need(c.run().actors() == 1, "run.actors", "1", std::to_string(c.run().actors()));
  need(c.actor().num_envs() == 1, "actor.num_envs", "1", std::to_string(c.actor().num_envs()));
  need(c.replay().chunk_length() == 1, "replay.chunk_length", "1", std::to_string(c.replay().chunk_length()));
  need(c.replay().samples_per_insert() == batch, "replay.samples_per_insert", Num(batch) + " (learner.batch)",
       Num(c.replay().samples_per_insert()));
  need(c.replay().error_buffer() == batch, "replay.error_buffer", Num(batch) + " (learner.batch)",
       Num(c.replay().error_buffer()));
  need(c.learner().publish_weights_every() == 1, "learner.publish_weights_every", "1",
       std::to_string(c.learner().publish_weights_every()));
  need(c.learner().requests_in_flight() == 1, "learner.requests_in_flight", "1",
       std::to_string(c.learner().requests_in_flight()));
  need(c.actor().weights_poll_every() == 1, "actor.weights_poll_every", "1",
       std::to_string(c.actor().weights_poll_every()));
  need(!c.actor().act_before_weights(), "actor.act_before_weights", "false", "true");
  if (wrong.empty()) return Status::Ok();
  std::string list;
  for (const std::string& w : wrong) list += (list.empty() ? "" : "; ") + w;
  return Field("run.lockstep", "true needs " + list);
}

}  // namespace

std::vector<int> TrainPersons(const ExperimentConfig& c) {
  if (c.data().train_persons_size() == 0) {
    // The paper's 1..10 less the held-out validation persons, so that setting val_persons
    // alone is enough to hold them out.
    const std::set<int> val(c.data().val_persons().begin(), c.data().val_persons().end());
    std::vector<int> train;
    for (int p = 1; p <= 10; ++p) {
      if (val.count(p) == 0) train.push_back(p);
    }
    return train;
  }
  return std::vector<int>(c.data().train_persons().begin(), c.data().train_persons().end());
}

std::vector<int> ValPersons(const ExperimentConfig& c) {
  return std::vector<int>(c.data().val_persons().begin(), c.data().val_persons().end());
}

std::vector<int> TestPersons(const ExperimentConfig& c) {
  if (c.data().test_persons_size() == 0) return {11, 12, 13, 14, 15};
  return std::vector<int>(c.data().test_persons().begin(), c.data().test_persons().end());
}

int NumActions(const ExperimentConfig& c) {
  if (c.env().kind() == "dcs") return 5;
  if (c.env().kind() == "ccs") return 7;
  return 0;
}

int ActionDim(const ExperimentConfig& c) { return c.env().kind() == "ccs-cont" ? 3 : 0; }

Status Validate(const ExperimentConfig& c, bool require_data) {
  if (c.name().empty()) return Field("name", "is empty");
  for (char ch : c.name()) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-' && ch != '.') {
      return Field("name", "'" + c.name() + "': only letters, digits, '_', '-', '.' are allowed");
    }
  }
  if (c.domain_id() > 230) return Field("domain_id", std::to_string(c.domain_id()) + " is outside 0..230");

  const DataConfig& d = c.data();
  if (require_data && !d.synthetic() && d.dir().empty()) {
    return Field("data.dir", "is empty and data.synthetic is false: say where the images are");
  }
  if (d.synthetic_persons() < 1 || d.synthetic_persons() > 15) {
    return Field("data.synthetic_persons", std::to_string(d.synthetic_persons()) + " is outside 1..15");
  }
  const std::vector<int> train = TrainPersons(c), test = TestPersons(c), val = ValPersons(c);
  CAMRL_RETURN_IF_ERROR(CheckPersons("data.train_persons", train));
  CAMRL_RETURN_IF_ERROR(CheckPersons("data.test_persons", test));
  CAMRL_RETURN_IF_ERROR(CheckPersons("data.val_persons", val));
  CAMRL_RETURN_IF_ERROR(CheckDisjoint("data.test_persons", test, "data.train_persons", train));
  CAMRL_RETURN_IF_ERROR(CheckDisjoint("data.val_persons", val, "data.train_persons", train));
  CAMRL_RETURN_IF_ERROR(CheckDisjoint("data.val_persons", val, "data.test_persons", test));
  if (train.empty()) {
    return Field("data.val_persons", ListPersons(val) + " leaves no train persons of 1..10; give data.train_persons");
  }
  if (d.synthetic()) {
    CAMRL_RETURN_IF_ERROR(CheckGenerated("data.train_persons", train, d.synthetic_persons()));
    // The validation persons select the model, so each one must exist; absent test persons
    // are only a note in the final table.
    CAMRL_RETURN_IF_ERROR(CheckGenerated("data.val_persons", val, d.synthetic_persons()));
  }

  const EnvConfig& e = c.env();
  CAMRL_RETURN_IF_ERROR(CheckChoice("env.kind", e.kind(), {"dcs", "ccs", "ccs-cont"}));
  CAMRL_RETURN_IF_ERROR(CheckChoice("env.reward", e.reward(), {"plain", "clipped", "hint"}));
  CAMRL_RETURN_IF_ERROR(CheckRange("env.e_thres", e.e_thres(), 0, 1, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("env.a_p", e.a_p(), 0, 100));
  CAMRL_RETURN_IF_ERROR(CheckRange("env.a_r", e.a_r(), 0, 100));
  CAMRL_RETURN_IF_ERROR(CheckChoice("env.continuous_rounding", e.continuous_rounding(), {"truncate", "nearest"}));
  if (e.continuous_rounding() != "truncate" && e.kind() != "ccs-cont")
    return Field("env.continuous_rounding",
                 "'" + e.continuous_rounding() + "' is about continuous actions, only for env.kind ccs-cont (got '" +
                     e.kind() + "')");
  CAMRL_RETURN_IF_ERROR(CheckChoice("env.face_centre", e.face_centre(), {"box", "code"}));
  if (e.face_centre() != "box" && e.kind() == "dcs")
    return Field("env.face_centre", "'" + e.face_centre() + "' is about the camera simulator's goal, only for env.kind ccs or ccs-cont (got 'dcs')");

  CAMRL_RETURN_IF_ERROR(ValidateRandomisation(c));

  CAMRL_RETURN_IF_ERROR(ValidateReplay(c));
  CAMRL_RETURN_IF_ERROR(ValidateLearner(c));
  CAMRL_RETURN_IF_ERROR(ValidateActor(c));

  const RunConfig& r = c.run();
  if (r.actors() < 1 || r.actors() > 64) return Field("run.actors", std::to_string(r.actors()) + " is outside 1..64");
  CAMRL_RETURN_IF_ERROR(CheckChoice("run.restart_policy", r.restart_policy(), {"never", "on-failure"}));
  CAMRL_RETURN_IF_ERROR(CheckRange("run.restart_backoff_s", r.restart_backoff_s(), 0, 3600));
  CAMRL_RETURN_IF_ERROR(CheckRange("run.stop_timeout_s", r.stop_timeout_s(), 0, 3600, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("run.progress_every_s", r.progress_every_s(), 0, 3600, true));
  CAMRL_RETURN_IF_ERROR(CheckRange("run.services_log_every_s", r.services_log_every_s(), 0, 3600));
  CAMRL_RETURN_IF_ERROR(CheckRange("actor.lockstep_timeout_s", c.actor().lockstep_timeout_s(), 0, 86400, true));
  if (r.lockstep()) CAMRL_RETURN_IF_ERROR(ValidateLockstep(c));

  const SecurityConfig& sec = c.security();
  if (sec.enabled()) {
    if (sec.dir().empty()) {
      return Field("security.dir", "is empty while security.enabled is true: run deploy/security/gen.sh " +
                                       c.name() + " DIR and set security.dir to DIR");
    }
    if (!std::ifstream(sec.dir() + "/governance.p7s").good() || !std::ifstream(sec.dir() + "/ca.pem").good()) {
      return Field("security.dir", "'" + sec.dir() + "' has no ca.pem/governance.p7s: run deploy/security/gen.sh " +
                                       c.name() + " " + sec.dir());
    }
  }
  return Status::Ok();
}

namespace {

StatusOr<ExperimentConfig> ParseOnly(const std::string& text, const std::string& name) {
  ExperimentConfig config;
  google::protobuf::TextFormat::Parser parser;
  ErrorCollector errors(name);
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &config)) {
    return InvalidArgumentError(errors.first().empty() ? name + ": cannot parse" : errors.first());
  }
  return config;
}

StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open config file");
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) return DataLossError(path + ": read error");
  return text.str();
}

}  // namespace

StatusOr<ExperimentConfig> ParseConfig(const std::string& text, const std::string& name) {
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, ParseOnly(text, name));
  Status s = Validate(config);
  if (!s.ok()) return InvalidArgumentError(name + ": " + s.message());
  return config;
}

StatusOr<ExperimentConfig> LoadConfig(const std::string& path) {
  CAMRL_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseConfig(text, path);
}

StatusOr<ExperimentConfig> LoadConfigUnvalidated(const std::string& path) {
  CAMRL_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseOnly(text, path);
}

std::string ToText(const ExperimentConfig& config) {
  std::string out;
  google::protobuf::TextFormat::PrintToString(config, &out);
  return out;
}

}  // namespace camrl::config
