// `camrl bench env`: simulator steps per second on one thread, an observation (uint8 frame
// and float tensor) produced at every step, beside an OpenCV baseline of the same CCS step.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/cli/commands.h"
#include "common/cli/progress.h"
#include "common/cpu/cpu_isa.h"
#include "common/data/dataset.h"
#include "common/env/crop_resize.h"
#include "common/env/env.h"
#include "common/env/simulators.h"
#include "common/env/test_env_data.h"

namespace camrl::cli {
namespace {

using env::Action;
using env::EnvKind;

struct BenchArgs {
  std::string data;
  int steps = 300000;
  bool json = false;
};

// Steps `env` for `steps` steps with a fixed, state-independent action pattern; `observe`
// produces the observation. `bar` counts the steps from `done_before` on.
template <typename Observe>
double StepsPerSecond(env::Env& e, int steps, Observe observe, ProgressBar* bar, double done_before) {
  std::vector<std::uint8_t> frame(kFrameBytes);
  std::vector<float> tensor(kFrameBytes);
  const int n_actions = env::NumDiscreteActions(e.kind());
  std::uint64_t episode = 0;
  e.Reset(episode++);
  float checksum = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) {
    Action a = n_actions > 0 ? Action::Discrete((i * 7 + i / 3) % n_actions)
                             : Action::Continuous(((i * 37) % 200) / 100.f - 1.f,
                                                  ((i * 53) % 200) / 100.f - 1.f,
                                                  ((i * 29) % 200) / 100.f - 1.f);
    if (e.Step(a).done) e.Reset(episode++);
    observe(e, frame.data(), tensor.data());
    checksum += tensor[i % kFrameBytes];
    if ((i & 8191) == 0) bar->Update(done_before + i);  // a clock read per 8k steps: not measurable
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (checksum == 12345.678f) std::fprintf(stderr, " ");  // keeps the work observable
  return steps / s;
}

// The baseline: the same CCS window through cv::resize and cv::Mat conversions.
void OpenCvObserve(env::Env& e, std::uint8_t* frame, float* tensor) {
  const auto& ccs = static_cast<const env::CcsEnv&>(e);
  const env::EnvState& s = e.state();
  cv::Mat full(env::kCcsFrameSide, env::kCcsFrameSide, CV_8UC3,
               const_cast<std::uint8_t*>(ccs.frame_pixels()));
  cv::Mat out(kFrameSide, kFrameSide, CV_8UC3, frame);
  cv::resize(full(cv::Rect(s.cx - s.z, s.cy - s.z, 2 * s.z, 2 * s.z)), out, out.size(), 0, 0,
             cv::INTER_LINEAR);
  cv::Mat t(kFrameSide, kFrameSide, CV_32FC3, tensor);
  out.convertTo(t, CV_32FC3);
  cv::subtract(t, cv::Scalar(kChannelMean[0], kChannelMean[1], kChannelMean[2]), t);
}

Status RunBench(const BenchArgs& args) {
  if (args.steps < 1000) return InvalidArgumentError("--steps must be >= 1000");
  std::shared_ptr<const env::EnvData> data;
  std::string source = "in-memory pattern images (4 subjects)";
  if (!args.data.empty()) {
    data::LoadOptions lo;
    lo.scenes = data::ScenePoses::kCcs;
    CAMRL_ASSIGN_OR_RETURN(data::Dataset ds, data::LoadHpid(args.data, data::DefaultTrainPersons(), lo));
    CAMRL_ASSIGN_OR_RETURN(data, env::PrepareEnvData(ds));
    source = args.data + " persons " + data::FormatPersonList(ds.persons);
  } else {
    data = env::testing::MakeTestEnvData(4);
  }
  auto ours = [](env::Env& e, std::uint8_t* f, float* t) { e.Observe(f, t); };
  ProgressOptions progress;
  progress.unit = "steps";
  ProgressBar bar("bench env", 4.0 * args.steps, progress);
  double rate[3];
  const EnvKind kinds[3] = {EnvKind::kDcs, EnvKind::kCcs, EnvKind::kCcsCont};
  for (int k = 0; k < 3; ++k) {
    CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> e, env::MakeEnv(kinds[k], data));
    rate[k] = StepsPerSecond(*e, args.steps, ours, &bar, double(k) * args.steps);
  }
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> base, env::MakeEnv(EnvKind::kCcs, data));
  const double baseline = StepsPerSecond(*base, args.steps, OpenCvObserve, &bar, 3.0 * args.steps);
  bar.set_done(4.0 * args.steps);
  bar.Finish();

  std::printf("camrl bench env: one thread, %d steps per kind, frame + tensor every step, %s path\n",
              args.steps, cpu::IsaName(cpu::ActiveIsa()));
  std::printf("data: %s\n", source.c_str());
  std::printf("  %-34s %12.0f steps/s\n", "dcs", rate[0]);
  std::printf("  %-34s %12.0f steps/s  (%s)\n", "ccs (precomputed bilinear, fused)", rate[1],
              env::CropResizer::Vectorised() ? "AVX-512 VBMI path" : "portable scalar path");
  std::printf("  %-34s %12.0f steps/s\n", "ccs-cont", rate[2]);
  std::printf("  %-34s %12.0f steps/s  (ours %.2fx)\n", "ccs baseline (cv::resize+convertTo)",
              baseline, rate[1] / baseline);
  if (args.json) {
    nlohmann::ordered_json j;
    j["dcs_steps_per_s"] = rate[0];
    j["ccs_steps_per_s"] = rate[1];
    j["ccs_cont_steps_per_s"] = rate[2];
    j["ccs_opencv_baseline_steps_per_s"] = baseline;
    j["steps"] = args.steps;
    j["ccs_kernel"] = env::CropResizer::Vectorised() ? "avx512vbmi" : "scalar";
    j["isa"] = cpu::IsaName(cpu::ActiveIsa());
    std::printf("%s\n", j.dump().c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddBenchEnvCommand(CLI::App& bench) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = bench.add_subcommand(
      "env", "Simulator steps/s for dcs, ccs, ccs-cont on one thread (observation every step), "
             "with an OpenCV baseline of the CCS step");
  cmd->add_option("--data", args->data,
                  "HPID-layout directory to load persons 01-10 from (default: in-memory images)");
  cmd->add_option("--steps", args->steps, "steps per kind")->capture_default_str();
  cmd->add_flag("--json", args->json, "also print one JSON line: dcs_steps_per_s, ccs_steps_per_s, ccs_cont_steps_per_s");
  cmd->callback([args] { ExitOnError("bench env", RunBench(*args)); });
}

}  // namespace camrl::cli
