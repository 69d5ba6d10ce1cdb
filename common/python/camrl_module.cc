// camrl._camrl: the simulators, the vectorised env, the greedy network agents and the
// paper's evaluation protocol, from the same C++ the `camrl` binary runs, for Python.
// The Python package beside this file (common/python/camrl) wraps these classes in the
// Gymnasium API; nothing here imports numpy until an array is made.
//
// Errors: a non-OK Status becomes ValueError (invalid argument, failed precondition, data
// loss), FileNotFoundError (not found) or RuntimeError (the rest), with the Status message.
// Calls that would trip a CAMRL_CHECK in C++ (an action out of range, a step after the
// episode ended) are refused here with a Python exception first, so Python never aborts.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/cpu/cpu_isa.h"
#include "common/data/dataset.h"
#include "common/data/synth.h"
#include "common/env/agent.h"
#include "common/env/crop_resize.h"
#include "common/env/env.h"
#include "common/env/env_data.h"
#include "common/env/evaluate.h"
#include "common/env/rng.h"
#include "common/env/test_env_data.h"
#include "common/env/vec_env.h"
#include "common/frame.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "learner/network_agents.h"
#include "learner/pose_training.h"

namespace py = pybind11;

namespace camrl::python {
namespace {

using env::Action;
using env::EnvKind;
using env::EnvState;

// ---- errors ------------------------------------------------------------------------------

[[noreturn]] void ThrowStatus(const Status& s) {
  PyObject* type = PyExc_RuntimeError;
  switch (s.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kFailedPrecondition:
    case StatusCode::kDataLoss:
      type = PyExc_ValueError;
      break;
    case StatusCode::kNotFound:
      type = PyExc_FileNotFoundError;
      break;
    case StatusCode::kDeadlineExceeded:
      type = PyExc_TimeoutError;
      break;
    default:
      break;
  }
  PyErr_SetString(type, s.message().c_str());
  throw py::error_already_set();
}

void Check(const Status& s) {
  if (!s.ok()) ThrowStatus(s);
}

template <typename T>
T Unwrap(StatusOr<T> s) {
  if (!s.ok()) ThrowStatus(s.status());
  return std::move(s).value();
}

[[noreturn]] void ThrowType(PyObject* type, const std::string& message) {
  PyErr_SetString(type, message.c_str());
  throw py::error_already_set();
}

std::string Repr(py::handle h) { return py::repr(h).cast<std::string>(); }

std::string ShapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// ---- data --------------------------------------------------------------------------------

// Prepared simulator images, shared (read-only) by every env made from them.
struct Data {
  std::shared_ptr<const env::EnvData> data;
  std::string root;
  std::string face_centre;
};

env::EnvDataOptions PrepOptions(bool dcs, bool ccs, const std::string& face_centre) {
  env::EnvDataOptions prep;
  prep.dcs = dcs;
  prep.ccs = ccs;
  auto centre = env::ParseFaceCentre(face_centre);
  if (!centre.ok()) ThrowStatus(centre.status().WithContext("face_centre"));
  prep.face_centre = *centre;
  return prep;
}

std::shared_ptr<Data> LoadData(const std::string& root, const std::string& persons, bool dcs,
                               bool ccs, const std::string& face_centre) {
  if (!dcs && !ccs) ThrowType(PyExc_ValueError, "load_data: ask for dcs, ccs or both");
  auto list = data::ParsePersonList(persons);
  if (!list.ok()) ThrowStatus(list.status().WithContext("persons"));
  const env::EnvDataOptions prep = PrepOptions(dcs, ccs, face_centre);
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) {
    ThrowType(PyExc_FileNotFoundError,
              "data directory '" + root + "' does not exist (`camrl dataset synth --out DIR` or "
              "camrl.synthesize(DIR) writes the synthetic one)");
  }
  StatusOr<std::shared_ptr<const env::EnvData>> prepared = InternalError("not loaded");
  {
    py::gil_scoped_release release;
    auto ds = data::LoadHpid(root, *list, env::LoadOptionsFor(prep));
    prepared = ds.ok() ? env::PrepareEnvData(*ds, prep)
                       : StatusOr<std::shared_ptr<const env::EnvData>>(ds.status());
  }
  auto out = std::make_shared<Data>();
  out->data = Unwrap(std::move(prepared));
  out->root = root;
  out->face_centre = face_centre;
  return out;
}

// ---- options, states, info ---------------------------------------------------------------

EnvKind Kind(const std::string& name) { return Unwrap(env::ParseEnvKind(name)); }

env::EnvOptions MakeOptions(const std::string& reward, float e_thres, float a_p, float a_r,
                            int episode_length, float action_bound, bool round_to_nearest) {
  env::EnvOptions o;
  auto kind = env::ParseRewardKind(reward);
  if (!kind.ok()) ThrowStatus(kind.status().WithContext("reward"));
  o.reward.kind = *kind;
  o.reward.e_thres = e_thres;
  o.reward.a_p = a_p;
  o.reward.a_r = a_r;
  Check(env::ValidateRewardOptions(o.reward));
  if (episode_length < 0) ThrowType(PyExc_ValueError, "episode_length must be >= 1 (or None)");
  o.episode_length = episode_length;
  o.max_continuous_action = action_bound;
  o.round_to_nearest = round_to_nearest;
  return o;
}

// The figures the evaluation protocol averages over final states, computed exactly as
// env::Evaluate computes them (float arithmetic, then widened to double).
double PositionError(const EnvState& s) {
  return std::abs(s.cx - s.fx) + std::abs(s.cy - s.fy);
}

py::dict StateDict(EnvKind kind, const EnvState& s) {
  py::dict d;
  d["subject"] = s.subject;
  d["step"] = s.step;
  d["tilt"] = s.tilt;
  d["pan"] = s.pan;
  if (kind != EnvKind::kDcs) {
    d["cx"] = s.cx;
    d["cy"] = s.cy;
    d["z"] = s.z;
    d["fx"] = s.fx;
    d["fy"] = s.fy;
    d["offset_x"] = s.offset_x;
    d["offset_y"] = s.offset_y;
  }
  return d;
}

py::dict InfoDict(EnvKind kind, const EnvState& s, float error, std::uint64_t episode_seed) {
  py::dict d;
  d["error"] = error;
  if (kind == EnvKind::kDcs) {
    d["tilt_error_deg"] = static_cast<double>(std::abs(s.tilt));
    d["pan_error_deg"] = static_cast<double>(std::abs(s.pan));
  } else {
    d["position_error_px"] = PositionError(s);
    d["zoom_error_px"] = static_cast<double>(std::abs(s.z - env::kCcsTargetZoom));
  }
  d["step"] = s.step;
  d["episode_seed"] = episode_seed;
  d["state"] = StateDict(kind, s);
  return d;
}

py::array_t<std::uint8_t> NewFrame() { return py::array_t<std::uint8_t>({kFrameSide, kFrameSide, kFrameChannels}); }

// One discrete action from an int-like Python object (int, numpy integer, 0-d int array).
int DiscreteAction(EnvKind kind, py::handle a) {
  const int n = env::NumDiscreteActions(kind);
  PyObject* index = PyNumber_Index(a.ptr());
  if (index == nullptr) {
    PyErr_Clear();
    ThrowType(PyExc_TypeError, std::string(env::EnvKindName(kind)) + " takes an integer action in 0.." +
                                   std::to_string(n - 1) + ", got " + Repr(a));
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index, &overflow);
  Py_DECREF(index);
  if (overflow != 0 || v < 0 || v >= n) {
    ThrowType(PyExc_ValueError, std::string(env::EnvKindName(kind)) + " has " + std::to_string(n) +
                                    " actions (0.." + std::to_string(n - 1) + "), got " + Repr(a));
  }
  return static_cast<int>(v);
}

// A float array of `count` values from any number-like array (ints and floats).
py::array_t<float, py::array::c_style | py::array::forcecast> FloatArray(py::handle a, const char* what) {
  py::array arr = py::array::ensure(a);
  if (!arr) ThrowType(PyExc_TypeError, std::string(what) + ": expected numbers, got " + Repr(a));
  const char k = arr.dtype().kind();
  if (k != 'f' && k != 'i' && k != 'u') {
    ThrowType(PyExc_TypeError, std::string(what) + ": expected numbers, got dtype " +
                                   py::str(arr.dtype()).cast<std::string>());
  }
  return py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(arr);
}

Action ParseAction(EnvKind kind, py::handle a) {
  if (!env::IsContinuous(kind)) return Action::Discrete(DiscreteAction(kind, a));
  auto f = FloatArray(a, "ccs-cont action");
  if (f.size() != 3) {
    ThrowType(PyExc_ValueError, "ccs-cont takes 3 numbers (pan x, pan y, zoom) in [-1, 1], got shape " +
                                    ShapeOf(f));
  }
  return Action::Continuous(f.data()[0], f.data()[1], f.data()[2]);
}

// ---- the single env ------------------------------------------------------------------------

// Episode seeds: the stream of env i of a VecEnv made with seed s is the stream of an Env
// made with seed s + i, so a VecEnv's env i replays a single env seeded s + i.
std::uint64_t StreamOf(std::uint64_t seed) { return env::SplitMix64(&seed); }

class PyEnv {
 public:
  PyEnv(const std::string& kind, std::shared_ptr<Data> data, const env::EnvOptions& options,
        std::uint64_t seed, bool terminate_at_end)
      : kind_(Kind(kind)), data_(std::move(data)), terminate_(terminate_at_end),
        stream_(StreamOf(seed)) {
    env_ = Unwrap(env::MakeEnv(kind_, data_->data, options));
  }

  EnvKind kind() const { return kind_; }
  int episode_length() const { return env_->episode_length(); }

  py::tuple Reset(std::optional<std::uint64_t> seed, std::optional<std::uint64_t> episode_seed) {
    if (seed) stream_ = StreamOf(*seed);
    episode_seed_ = episode_seed ? *episode_seed : env::SplitMix64(&stream_);
    env_->Reset(episode_seed_);
    started_ = true;
    py::array_t<std::uint8_t> obs = NewFrame();
    env_->Observe(obs.mutable_data(), nullptr);
    return py::make_tuple(obs, InfoDict(kind_, env_->state(), env_->error(), episode_seed_));
  }

  py::tuple Step(py::handle action) {
    if (!started_) ThrowType(PyExc_RuntimeError, "step() before reset(): call reset() first");
    if (env_->state().step >= env_->episode_length()) {
      ThrowType(PyExc_RuntimeError, "step() after the episode ended (" + std::to_string(env_->state().step) +
                                        " steps of " + std::to_string(env_->episode_length()) +
                                        "): call reset()");
    }
    const Action a = ParseAction(kind_, action);
    const env::StepResult r = env_->Step(a);
    py::array_t<std::uint8_t> obs = NewFrame();
    env_->Observe(obs.mutable_data(), nullptr);
    const bool terminated = r.done && terminate_, truncated = r.done && !terminate_;
    return py::make_tuple(obs, r.reward, terminated, truncated,
                          InfoDict(kind_, env_->state(), r.error, episode_seed_));
  }

  py::array_t<std::uint8_t> Frame(bool rgb) const {
    py::array_t<std::uint8_t> obs = NewFrame();
    env_->Observe(obs.mutable_data(), nullptr);
    if (rgb) {
      std::uint8_t* p = obs.mutable_data();
      for (int i = 0; i < kFramePixels; ++i) std::swap(p[3 * i], p[3 * i + 2]);
    }
    return obs;
  }

  py::dict State() const { return StateDict(kind_, env_->state()); }
  float error() const { return env_->error(); }

 private:
  EnvKind kind_;
  std::shared_ptr<Data> data_;
  std::unique_ptr<env::Env> env_;
  bool terminate_;
  std::uint64_t stream_;
  std::uint64_t episode_seed_ = 0;
  bool started_ = false;
};

// ---- the vectorised env --------------------------------------------------------------------

// Owns every output buffer; Python sees them as numpy views made once (PyVecEnv::Views),
// which every reset/step overwrites in place. Steps all envs in one call without the GIL.
class PyVecEnv {
 public:
  PyVecEnv(const std::string& kind, std::shared_ptr<Data> data, const env::EnvOptions& options,
           int num_envs, std::uint64_t seed, bool tensors, bool terminate_at_end)
      : kind_(Kind(kind)), data_(std::move(data)), options_(options), terminate_(terminate_at_end) {
    if (num_envs < 1) ThrowType(PyExc_ValueError, "num_envs must be >= 1, got " + std::to_string(num_envs));
    vec_ = Unwrap(env::VecEnv::Create(kind_, data_->data, options_, num_envs, seed));
    num_envs_ = num_envs;
    episode_length_ = vec_->env(0).episode_length();
    const std::size_t n = num_envs;
    frames_.resize(n * kFrameBytes);
    final_frames_.resize(n * kFrameBytes);
    if (tensors) tensors_.resize(n * kFrameBytes);
    results_.resize(n);
    states_.resize(n);
    final_states_.resize(n);
    rewards_.resize(n);
    errors_.resize(n);
    terminated_.resize(n);
    truncated_.resize(n);
    done_.resize(n);
    err_a_.resize(n);
    err_b_.resize(n);
    steps_.resize(n);
    subjects_.resize(n);
  }

  int size() const { return num_envs_; }
  EnvKind kind() const { return kind_; }
  int episode_length() const { return episode_length_; }

  // Locking: mu_ is taken only without the GIL, and the GIL is never taken while holding it,
  // so two Python threads sharing one vec env serialise instead of racing or deadlocking.
  void Reset(std::optional<std::uint64_t> seed) {
    std::unique_ptr<env::VecEnv> fresh;
    if (seed) fresh = Unwrap(env::VecEnv::Create(kind_, data_->data, options_, size(), *seed));
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mu_);
    if (fresh) vec_ = std::move(fresh);
    vec_->Reset(Out());
    for (int i = 0; i < size(); ++i) {
      rewards_[i] = 0;
      errors_[i] = vec_->env(i).error();
      terminated_[i] = truncated_[i] = done_[i] = false;
      Figures(i, states_[i]);
    }
  }

  void Step(py::handle actions) {
    const std::vector<Action> parsed = ParseActions(actions);
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mu_);
    env::StepBatch step;
    step.results = results_.data();
    step.final_states = final_states_.data();
    step.final_frames = final_frames_.data();
    vec_->Step(parsed.data(), Out(), step);
    for (int i = 0; i < size(); ++i) {
      const env::StepResult& r = results_[i];
      rewards_[i] = r.reward;
      errors_[i] = r.error;
      done_[i] = r.done;
      terminated_[i] = r.done && terminate_;
      truncated_[i] = r.done && !terminate_;
      Figures(i, final_states_[i]);
    }
  }

  // The views, made once; each keeps `self` (this object) alive.
  static py::dict Views(py::object self) {
    PyVecEnv& v = self.cast<PyVecEnv&>();
    const py::ssize_t n = v.size();
    auto view = [&](auto& buffer, std::vector<py::ssize_t> shape) {
      using T = std::decay_t<decltype(buffer[0])>;
      return py::array_t<T>(shape, buffer.data(), self);
    };
    const std::vector<py::ssize_t> frames = {n, kFrameSide, kFrameSide, kFrameChannels};
    py::dict d;
    d["obs"] = view(v.frames_, frames);
    d["final_obs"] = view(v.final_frames_, frames);
    if (!v.tensors_.empty()) d["tensors"] = view(v.tensors_, frames);
    d["rewards"] = view(v.rewards_, {n});
    d["errors"] = view(v.errors_, {n});
    d["terminated"] = view(v.terminated_, {n});
    d["truncated"] = view(v.truncated_, {n});
    d["done"] = view(v.done_, {n});
    d["step"] = view(v.steps_, {n});
    d["subject"] = view(v.subjects_, {n});
    if (v.kind_ == EnvKind::kDcs) {
      d["tilt_error_deg"] = view(v.err_a_, {n});
      d["pan_error_deg"] = view(v.err_b_, {n});
    } else {
      d["position_error_px"] = view(v.err_a_, {n});
      d["zoom_error_px"] = view(v.err_b_, {n});
    }
    return d;
  }

  py::dict State(int i) {
    if (i < 0 || i >= size()) ThrowType(PyExc_IndexError, "env index " + std::to_string(i) + " out of range");
    EnvState s;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mu_);
      s = vec_->env(i).state();
    }
    return StateDict(kind_, s);
  }

 private:
  env::ObservationBatch Out() {
    env::ObservationBatch out;
    out.frames = frames_.data();
    out.tensors = tensors_.empty() ? nullptr : tensors_.data();
    out.states = states_.data();
    return out;
  }

  void Figures(int i, const EnvState& s) {
    steps_[i] = s.step;
    subjects_[i] = s.subject;
    if (kind_ == EnvKind::kDcs) {
      err_a_[i] = std::abs(s.tilt);
      err_b_[i] = std::abs(s.pan);
    } else {
      err_a_[i] = PositionError(s);
      err_b_[i] = std::abs(s.z - env::kCcsTargetZoom);
    }
  }

  std::vector<Action> ParseActions(py::handle actions) const {
    const py::ssize_t n = size();
    std::vector<Action> out(n);
    py::array arr = py::array::ensure(actions);
    if (!arr) ThrowType(PyExc_TypeError, "actions: expected an array, got " + Repr(actions));
    if (!env::IsContinuous(kind_)) {
      const char k = arr.dtype().kind();
      if (k != 'i' && k != 'u' && k != 'b') {
        ThrowType(PyExc_TypeError, std::string(env::EnvKindName(kind_)) + " takes integer actions, got dtype " +
                                       py::str(arr.dtype()).cast<std::string>());
      }
      auto a = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
      if (a.ndim() != 1 || a.shape(0) != n) {
        ThrowType(PyExc_ValueError, "actions: expected shape (" + std::to_string(n) + ",), got " + ShapeOf(a));
      }
      const int count = env::NumDiscreteActions(kind_);
      const std::int64_t* p = a.data();
      for (py::ssize_t i = 0; i < n; ++i) {
        if (p[i] < 0 || p[i] >= count) {
          ThrowType(PyExc_ValueError, "actions[" + std::to_string(i) + "] is " + std::to_string(p[i]) + ": " +
                                          env::EnvKindName(kind_) + " has " + std::to_string(count) +
                                          " actions (0.." + std::to_string(count - 1) + ")");
        }
        out[i] = Action::Discrete(static_cast<int>(p[i]));
      }
      return out;
    }
    auto a = FloatArray(arr, "actions");
    if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != 3) {
      ThrowType(PyExc_ValueError, "actions: expected shape (" + std::to_string(n) + ", 3), got " + ShapeOf(a));
    }
    const float* p = a.data();
    for (py::ssize_t i = 0; i < n; ++i) out[i] = Action::Continuous(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    return out;
  }

  EnvKind kind_;
  std::shared_ptr<Data> data_;
  env::EnvOptions options_;
  bool terminate_;
  std::unique_ptr<env::VecEnv> vec_;
  int num_envs_ = 0, episode_length_ = 0;
  std::mutex mu_;
  std::vector<std::uint8_t> frames_, final_frames_;
  std::vector<float> tensors_;
  std::vector<env::StepResult> results_;
  std::vector<EnvState> states_, final_states_;
  std::vector<float> rewards_, errors_;
  // numpy's bool is one byte, as C++'s is here (std::vector<bool> has no data()).
  struct Flags {
    std::unique_ptr<bool[]> p;
    void resize(std::size_t k) { p.reset(new bool[k]()); }
    bool& operator[](std::size_t i) { return p[i]; }
    bool* data() { return p.get(); }
  };
  Flags terminated_, truncated_, done_;
  std::vector<double> err_a_, err_b_;
  std::vector<std::int32_t> steps_, subjects_;
};

// ---- agents --------------------------------------------------------------------------------

class PyAgent {
 public:
  PyAgent(std::unique_ptr<env::Agent> agent, EnvKind kind, std::string source)
      : agent_(std::move(agent)), kind_(kind), source_(std::move(source)) {}

  std::string name() const { return agent_->name(); }
  EnvKind kind() const { return kind_; }
  const std::string& source() const { return source_; }
  env::Agent& agent() { return *agent_; }
  std::mutex& mutex() { return mu_; }

  // obs: (64, 64, 3) -> one action; (N, 64, 64, 3) -> N actions. uint8 BGR frames.
  py::object Act(py::handle obs) {
    py::array arr = py::array::ensure(obs);
    if (!arr) ThrowType(PyExc_TypeError, "act: expected uint8 frames, got " + Repr(obs));
    if (arr.dtype().kind() != 'u' || arr.dtype().itemsize() != 1) {
      ThrowType(PyExc_TypeError, "act: observations must be uint8 BGR frames (64, 64, 3) or (N, 64, 64, 3), got dtype " +
                                     py::str(arr.dtype()).cast<std::string>());
    }
    const bool single = arr.ndim() == 3;
    const int o = single ? 0 : 1;
    if ((arr.ndim() != 3 && arr.ndim() != 4) || arr.shape(o) != kFrameSide || arr.shape(o + 1) != kFrameSide ||
        arr.shape(o + 2) != kFrameChannels) {
      ThrowType(PyExc_ValueError, "act: observations must have shape (64, 64, 3) or (N, 64, 64, 3), got " + ShapeOf(arr));
    }
    auto frames = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(arr);
    const int n = single ? 1 : static_cast<int>(arr.shape(0));
    std::vector<Action> actions(n);
    Status st;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mu_);
      env::AgentInput in{kind_, n, nullptr, frames.data(), nullptr};
      st = agent_->Act(in, actions.data());
    }
    Check(st);
    if (!env::IsContinuous(kind_)) {
      if (single) return py::int_(actions[0].discrete);
      py::array_t<std::int64_t> out(n);
      for (int i = 0; i < n; ++i) out.mutable_data()[i] = actions[i].discrete;
      return out;
    }
    py::array_t<float> out(single ? std::vector<py::ssize_t>{3} : std::vector<py::ssize_t>{n, 3});
    for (int i = 0; i < n; ++i) std::memcpy(out.mutable_data() + 3 * i, actions[i].continuous.data(), 3 * sizeof(float));
    return out;
  }

 private:
  std::unique_ptr<env::Agent> agent_;
  EnvKind kind_;
  std::string source_;
  std::mutex mu_;
};

std::string SignatureField(const std::string& signature, const std::string& key) {
  std::size_t at = signature.find(key + "=");
  if (at == std::string::npos) return "";
  at += key.size() + 1;
  const std::size_t end = signature.find_first_of(",)", at);
  return signature.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

std::shared_ptr<PyAgent> LoadAgent(const std::string& path, const std::string& kind_name,
                                   const std::string& network) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    ThrowType(PyExc_FileNotFoundError, path + ": no such checkpoint file");
  }
  StatusOr<nn::LearnerState> state = InternalError("not loaded");
  {
    py::gil_scoped_release release;
    state = checkpoint::LoadCheckpointFile(path);
  }
  if (!state.ok()) ThrowStatus(state.status());
  const std::string& algorithm = state->algorithm;
  std::optional<EnvKind> kind;
  if (!kind_name.empty()) kind = Kind(kind_name);
  if (algorithm == "ddqn" && !kind) {
    const std::string outputs =
        state->networks.empty() ? "" : SignatureField(state->networks[0].signature, "outputs");
    if (outputs == "5") {
      kind = EnvKind::kDcs;
    } else if (outputs == "7") {
      kind = EnvKind::kCcs;
    } else {
      ThrowType(PyExc_ValueError, path + ": a DDQN checkpoint with " + (outputs.empty() ? "no" : outputs) +
                                      " outputs fits neither dcs (5) nor ccs (7); pass env=");
    }
  }
  if (algorithm == "ddpg" && !kind) kind = EnvKind::kCcsCont;
  if (algorithm == "pose" && !kind) kind = EnvKind::kDcs;
  if (algorithm != "ddqn" && algorithm != "ddpg" && algorithm != "pose") {
    ThrowType(PyExc_ValueError, path + ": checkpoint of algorithm '" + algorithm + "' (expected ddqn, ddpg or pose)");
  }
  if (algorithm == "pose" && !network.empty()) {
    ThrowType(PyExc_ValueError, path + ": network= picks a network of a dqn or ddpg checkpoint; a pose "
                                       "checkpoint has none to pick");
  }
  StatusOr<std::unique_ptr<env::Agent>> agent = InternalError("not loaded");
  {
    py::gil_scoped_release release;
    if (algorithm == "ddqn") {
      agent = learner::LoadDqnAgent(path, *kind, network);
    } else if (algorithm == "ddpg") {
      agent = learner::LoadDdpgAgent(path, *kind, network);
    } else {
      agent = learner::LoadPoseRegressionAgent(path, *kind);
    }
  }
  return std::make_shared<PyAgent>(Unwrap(std::move(agent)), *kind, path);
}

std::shared_ptr<PyAgent> BuiltinAgent(const std::string& name, const std::string& kind_name) {
  env::AgentRegistry registry;
  env::AddBuiltinAgents(&registry);
  env::AgentArgs args;
  args.kind = Kind(kind_name);
  return std::make_shared<PyAgent>(Unwrap(registry.Create(name, args)), args.kind, "builtin");
}

// Forwards to a C++ agent, and checks for Ctrl-C (a Python signal) once per batch step.
class InterruptibleAgent final : public env::Agent {
 public:
  InterruptibleAgent(env::Agent* inner, std::exception_ptr* error) : inner_(inner), error_(error) {}
  std::string name() const override { return inner_->name(); }
  Status Act(const env::AgentInput& in, Action* actions) override {
    {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        *error_ = std::make_exception_ptr(py::error_already_set());
        return CancelledError("interrupted");
      }
    }
    return inner_->Act(in, actions);
  }

 private:
  env::Agent* inner_;
  std::exception_ptr* error_;
};

// A Python callable f(obs) -> actions: obs a fresh (n, 64, 64, 3) uint8 BGR array, the
// actions n ints (discrete) or an (n, 3) float array (ccs-cont). An exception it raises
// ends the evaluation and is re-raised as it was.
class CallableAgent final : public env::Agent {
 public:
  CallableAgent(py::object fn, std::string name, std::exception_ptr* error)
      : fn_(std::move(fn)), name_(std::move(name)), error_(error) {}
  ~CallableAgent() override {
    py::gil_scoped_acquire acquire;
    fn_ = py::object();
  }
  std::string name() const override { return name_; }

  Status Act(const env::AgentInput& in, Action* actions) override {
    py::gil_scoped_acquire acquire;
    try {
      py::array_t<std::uint8_t> obs({static_cast<py::ssize_t>(in.n), py::ssize_t{kFrameSide},
                                     py::ssize_t{kFrameSide}, py::ssize_t{kFrameChannels}});
      std::memcpy(obs.mutable_data(), in.frames, static_cast<std::size_t>(in.n) * kFrameBytes);
      py::object result = fn_(obs);
      py::array arr = py::array::ensure(result);
      if (!arr) return InvalidArgumentError("agent " + name_ + " returned " + Repr(result) + ", not actions");
      if (!env::IsContinuous(in.kind)) {
        const char k = arr.dtype().kind();
        if (k != 'i' && k != 'u') {
          return InvalidArgumentError("agent " + name_ + " returned dtype " + py::str(arr.dtype()).cast<std::string>() +
                                      "; " + env::EnvKindName(in.kind) + " takes integer actions");
        }
        auto a = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
        if (a.size() != in.n || a.ndim() > 1) {
          return InvalidArgumentError("agent " + name_ + " returned shape " + ShapeOf(a) + " for " +
                                      std::to_string(in.n) + " observations");
        }
        const int count = env::NumDiscreteActions(in.kind);
        for (int i = 0; i < in.n; ++i) {
          const std::int64_t v = a.data()[i];
          if (v < 0 || v >= count) {
            return InvalidArgumentError("agent " + name_ + " returned action " + std::to_string(v) + "; " +
                                        env::EnvKindName(in.kind) + " has " + std::to_string(count) + " actions");
          }
          actions[i] = Action::Discrete(static_cast<int>(v));
        }
        return Status::Ok();
      }
      const char k = arr.dtype().kind();
      if (k != 'f' && k != 'i' && k != 'u') {
        return InvalidArgumentError("agent " + name_ + " returned dtype " + py::str(arr.dtype()).cast<std::string>() +
                                    "; ccs-cont takes float actions");
      }
      auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(arr);
      if (a.size() != 3 * static_cast<py::ssize_t>(in.n) || a.shape(a.ndim() - 1) != 3) {
        return InvalidArgumentError("agent " + name_ + " returned shape " + ShapeOf(a) + "; expected (" +
                                    std::to_string(in.n) + ", 3)");
      }
      for (int i = 0; i < in.n; ++i) {
        actions[i] = Action::Continuous(a.data()[3 * i], a.data()[3 * i + 1], a.data()[3 * i + 2]);
      }
      return Status::Ok();
    } catch (...) {
      *error_ = std::current_exception();
      return CancelledError("the Python agent raised");
    }
  }

 private:
  py::object fn_;
  std::string name_;
  std::exception_ptr* error_;
};

py::dict ResultDict(const env::EvalResult& r, const std::string& split, const std::string& agent,
                    const std::string& split_label) {
  // The keys and values of `camrl eval --json`, from the same function (its doubles are
  // written to round-trip), so the two cannot drift apart.
  const std::string json = env::EvalResultJson(r, split, agent);
  py::dict d = py::module_::import("json").attr("loads")(json);
  d["table"] = env::EvalResultTable(r, split_label, agent);
  d["json"] = json;
  py::list initial, final_states;
  for (const EnvState& s : r.initial_states) initial.append(StateDict(r.kind, s));
  for (const EnvState& s : r.final_states) final_states.append(StateDict(r.kind, s));
  d["initial_states"] = initial;
  d["final_states"] = final_states;
  return d;
}

// `agent`: a PyAgent, or any callable (see CallableAgent).
py::dict Evaluate(const std::string& kind_name, std::shared_ptr<Data> data, py::object agent,
                  const std::string& agent_name, const env::EnvOptions& env_options, int episodes,
                  std::uint64_t seed, int batch, const std::string& split, const std::string& split_label) {
  const EnvKind kind = Kind(kind_name);
  env::EvalOptions options;
  options.episodes = episodes;
  options.seed = seed;
  options.batch = batch;
  options.env = env_options;
  std::exception_ptr error;
  std::unique_ptr<env::Agent> wrapper;
  std::mutex* agent_mutex = nullptr;
  std::string name = agent_name;
  if (py::isinstance<PyAgent>(agent)) {
    PyAgent& a = agent.cast<PyAgent&>();
    if (a.kind() != kind) {
      ThrowType(PyExc_ValueError, "agent '" + a.name() + "' acts in " + env::EnvKindName(a.kind()) +
                                      ", not in " + kind_name);
    }
    agent_mutex = &a.mutex();
    wrapper = std::make_unique<InterruptibleAgent>(&a.agent(), &error);
    if (name.empty()) name = a.name();
  } else {
    if (!PyCallable_Check(agent.ptr())) ThrowType(PyExc_TypeError, "agent: expected a camrl.Agent or a callable");
    if (name.empty()) name = "python";
    wrapper = std::make_unique<CallableAgent>(agent, name, &error);
  }
  StatusOr<env::EvalResult> result = InternalError("not run");
  {
    py::gil_scoped_release release;
    std::unique_lock<std::mutex> lock;  // taken without the GIL (see PyVecEnv)
    if (agent_mutex != nullptr) lock = std::unique_lock<std::mutex>(*agent_mutex);
    result = env::Evaluate(kind, data->data, *wrapper, options);
    wrapper.reset();  // (a CallableAgent takes the GIL to drop its callable)
  }
  if (error) std::rethrow_exception(error);
  return ResultDict(Unwrap(std::move(result)), split, name, split_label);
}

}  // namespace
}  // namespace camrl::python

PYBIND11_MODULE(_camrl, m) {
  using namespace camrl;
  using namespace camrl::python;
  m.doc() = "camrl's simulators, agents and evaluation protocol (the C++ of build/bin/camrl)";
  // A CAMRL_ISA this CPU cannot run fails the import with its reason, instead of an abort
  // at the first kernel call.
  if (const char* error = cpu::CheckIsaEnvironment()) throw std::runtime_error(error);
  m.def("isa", [] { return cpu::IsaName(cpu::ActiveIsa()); },
        "the instruction-set path of the NN kernels: baseline, avx2 or avx512 (CAMRL_ISA forces one)");

  m.attr("FRAME_SIDE") = kFrameSide;
  m.attr("FRAME_CHANNELS") = kFrameChannels;
  m.attr("CHANNEL_MEAN_BGR") = py::make_tuple(kChannelMean[0], kChannelMean[1], kChannelMean[2]);
  m.attr("DEFAULT_EVAL_SEED") = env::kDefaultEvalSeed;
  m.attr("MAX_UNCLIPPED_ACTION") = env::kMaxUnclippedAction;

  m.def("num_discrete_actions", [](const std::string& kind) { return env::NumDiscreteActions(Kind(kind)); });
  m.def("continuous_action_dims", [](const std::string& kind) { return env::ContinuousActionDims(Kind(kind)); });
  m.def("default_episode_length", [](const std::string& kind) { return env::DefaultEpisodeLength(Kind(kind)); });
  m.def("eval_episode_seed", &env::EvalEpisodeSeed, py::arg("seed"), py::arg("episode"),
        "The episode seed of episode k of the evaluation protocol (what reset(options={'episode_seed': ...}) takes).");
  m.def("parse_persons", [](const std::string& text) { return Unwrap(data::ParsePersonList(text)); });
  m.def("format_persons", &data::FormatPersonList);
  m.def("ccs_kernel", [] { return env::CropResizer::Vectorised() ? "avx512vbmi" : "scalar"; });

  py::class_<Data, std::shared_ptr<Data>>(m, "Data", "Simulator images loaded from an HPID-layout directory")
      .def_property_readonly("root", [](const Data& d) { return d.root; })
      .def_property_readonly("persons", [](const Data& d) { return d.data->persons; })
      .def_property_readonly("num_subjects", [](const Data& d) { return d.data->subjects.size(); })
      .def_property_readonly("has_dcs", [](const Data& d) { return d.data->has_dcs; })
      .def_property_readonly("has_ccs", [](const Data& d) { return d.data->has_ccs; })
      .def_property_readonly("face_centre", [](const Data& d) { return d.face_centre; })
      .def("__repr__", [](const Data& d) {
        return "camrl.Data(root='" + d.root + "', persons='" + data::FormatPersonList(d.data->persons) + "', " +
               std::to_string(d.data->subjects.size()) + " subjects" + (d.data->has_dcs ? ", dcs" : "") +
               (d.data->has_ccs ? ", ccs" : "") + ")";
      });
  m.def("load_data", &LoadData, py::arg("root"), py::arg("persons"), py::arg("dcs"), py::arg("ccs"),
        py::arg("face_centre") = "box");
  m.def(
      "pattern_data",
      [](int subjects) {
        if (subjects < 1 || subjects > 64) ThrowType(PyExc_ValueError, "subjects must be in 1..64");
        auto d = std::make_shared<Data>();
        d->data = env::testing::MakeTestEnvData(subjects);
        d->root = "<in-memory pattern images>";
        d->face_centre = "box";
        return d;
      },
      py::arg("subjects") = 4,
      "In-memory pattern images (common/env/test_env_data.h), what `camrl bench env` steps without --data.");
  m.def(
      "synthesize",
      [](const std::string& out, int persons, std::uint64_t seed, int threads) {
        data::SynthOptions o;
        o.persons = persons;
        o.seed = seed;
        o.threads = threads;
        if (persons < 1 || persons > data::kMaxPerson) ThrowType(PyExc_ValueError, "persons must be in 1..15");
        if (threads < 1) ThrowType(PyExc_ValueError, "threads must be >= 1");
        Status st;
        {
          py::gil_scoped_release release;
          st = data::WriteSyntheticHpid(out, o);
        }
        Check(st);
      },
      py::arg("out"), py::arg("persons") = 15, py::arg("seed") = 1, py::arg("threads") = 2);

  m.def("make_options", &MakeOptions, py::arg("reward"), py::arg("e_thres"), py::arg("a_p"), py::arg("a_r"),
        py::arg("episode_length"), py::arg("action_bound"), py::arg("round_to_nearest"));
  py::class_<env::EnvOptions>(m, "EnvOptions");

  py::class_<PyEnv>(m, "Env")
      .def(py::init<const std::string&, std::shared_ptr<Data>, const env::EnvOptions&, std::uint64_t, bool>(),
           py::arg("kind"), py::arg("data").none(false), py::arg("options"), py::arg("seed"), py::arg("terminate_at_end"))
      .def_property_readonly("kind", [](const PyEnv& e) { return env::EnvKindName(e.kind()); })
      .def_property_readonly("episode_length", &PyEnv::episode_length)
      .def("reset", &PyEnv::Reset, py::arg("seed") = py::none(), py::arg("episode_seed") = py::none())
      .def("step", &PyEnv::Step, py::arg("action"))
      .def("frame", &PyEnv::Frame, py::arg("rgb") = false)
      .def("state", &PyEnv::State)
      .def_property_readonly("error", &PyEnv::error);

  py::class_<PyVecEnv>(m, "VecEnv")
      .def(py::init<const std::string&, std::shared_ptr<Data>, const env::EnvOptions&, int, std::uint64_t, bool,
                    bool>(),
           py::arg("kind"), py::arg("data").none(false), py::arg("options"), py::arg("num_envs"), py::arg("seed"),
           py::arg("tensors"), py::arg("terminate_at_end"))
      .def_property_readonly("kind", [](const PyVecEnv& e) { return env::EnvKindName(e.kind()); })
      .def_property_readonly("num_envs", &PyVecEnv::size)
      .def_property_readonly("episode_length", &PyVecEnv::episode_length)
      .def("views", &PyVecEnv::Views)
      .def("reset", &PyVecEnv::Reset, py::arg("seed") = py::none())
      .def("step", &PyVecEnv::Step, py::arg("actions"))
      .def("state", &PyVecEnv::State, py::arg("index"));

  py::class_<PyAgent, std::shared_ptr<PyAgent>>(m, "Agent")
      .def_property_readonly("name", &PyAgent::name)
      .def_property_readonly("env", [](const PyAgent& a) { return env::EnvKindName(a.kind()); })
      .def_property_readonly("source", &PyAgent::source)
      .def("act", &PyAgent::Act, py::arg("obs"));
  m.def("load_agent", &LoadAgent, py::arg("path"), py::arg("kind") = "", py::arg("network") = "");
  m.def("builtin_agent", &BuiltinAgent, py::arg("name"), py::arg("kind"));

  m.def("evaluate", &Evaluate, py::arg("kind"), py::arg("data").none(false), py::arg("agent").none(false), py::arg("agent_name"),
        py::arg("options"), py::arg("episodes"), py::arg("seed"), py::arg("batch"), py::arg("split"),
        py::arg("split_label"));
}
