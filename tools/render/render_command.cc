// `camrl render`: pictures of an agent's control sequences (the paper's Figs. 5-7): per
// episode a PNG strip of every observation with the action and error, for CCS an overview
// of the frame with the windows, and the same episode as a video.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/cli/commands.h"
#include "common/data/dataset.h"
#include "common/data/synth.h"
#include "common/env/agent.h"
#include "tools/agents/agents.h"
#include "common/env/env_data.h"
#include "common/env/evaluate.h"
#include "tools/render/episode_pictures.h"
#include "tools/render/episode_record.h"
#include "tools/render/image_files.h"

namespace camrl::cli {
namespace {

namespace fs = std::filesystem;

struct RenderArgs {
  std::string env = "dcs";
  std::string agent;  // empty: dqn (dcs, ccs) / ddpg (ccs-cont) from --checkpoint
  std::string checkpoint;
  std::string model;    // --model: an exported agent (camrl export), run by agent onnx
  std::string network;  // --network: a role of the learner checkpoint (empty: the one it names)
  bool env_given = false;
  int episodes = 3;
  std::string out;
  std::string data;
  bool synthetic = false;
  std::string split = "train";
  std::string persons;  // empty: the split's default persons
  std::uint64_t seed = env::kDefaultEvalSeed;
  std::string video_ext = "avi";
  render::PictureOptions pictures;
};

// The agent to draw: --agent as given, else the one --checkpoint holds, whose env kind also
// replaces *kind unless --env named another (then the command refuses).
StatusOr<std::string> AgentName(const RenderArgs& a, const env::AgentRegistry& registry, env::EnvKind* kind) {
  if (!a.agent.empty()) return a.agent;
  if (a.checkpoint.empty() && a.model.empty()) {
    return InvalidArgumentError("give --checkpoint FILE or --model FILE.onnx (a trained agent) or --agent stay|oracle");
  }
  return registry.AgentOfFile(a.checkpoint, a.model, a.env_given, kind);
}

// With --synthetic, writes the synthetic set into `dir` unless one of `persons` is there.
Status EnsureData(const RenderArgs& a, const std::vector<int>& persons) {
  if (!a.synthetic) return Status::Ok();
  std::error_code ec;
  for (int p : persons) {
    if (fs::is_directory(fs::path(a.data) / data::HpidPersonDir(p), ec)) return Status::Ok();
  }
  data::SynthOptions options;  // the defaults of `camrl dataset synth`
  std::printf("render: writing the synthetic data set (%d persons, seed %llu) into %s ...\n",
              options.persons, static_cast<unsigned long long>(options.seed), a.data.c_str());
  std::fflush(stdout);
  return data::WriteSyntheticHpid(a.data, options).WithContext("--synthetic");
}

std::string EpisodeStem(const RenderArgs& a, int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "episode_%03d", k);
  return (fs::path(a.out) / buf).string();
}

Status RunRender(RenderArgs a) {
  render::QuietOpenCvLogging();
  CAMRL_ASSIGN_OR_RETURN(env::EnvKind kind, env::ParseEnvKind(a.env));
  if (a.episodes < 1) return InvalidArgumentError("--episodes must be >= 1");
  if (a.split != "train" && a.split != "test") {
    return InvalidArgumentError("--split must be train or test, got '" + a.split + "'");
  }
  if (a.video_ext != "avi" && a.video_ext != "mp4") {
    return InvalidArgumentError("--video must be avi or mp4, got '" + a.video_ext + "'");
  }
  CAMRL_RETURN_IF_ERROR(render::ValidatePictureOptions(a.pictures));
  std::vector<int> persons = a.split == "train" ? data::DefaultTrainPersons() : data::DefaultTestPersons();
  if (!a.persons.empty()) {
    auto parsed = data::ParsePersonList(a.persons);
    if (!parsed.ok()) return parsed.status().WithContext("--persons");
    persons = *parsed;
  }

  env::AgentRegistry registry;
  agents::AddAllAgents(&registry);
  CAMRL_ASSIGN_OR_RETURN(std::string agent_name, AgentName(a, registry, &kind));
  env::AgentArgs agent_args;
  agent_args.kind = kind;
  agent_args.checkpoint = a.checkpoint;
  agent_args.network = a.network;
  agent_args.model = a.model;
  agent_args.seed = a.seed;
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<env::Agent> agent, registry.Create(agent_name, agent_args));

  CAMRL_RETURN_IF_ERROR(EnsureData(a, persons));
  data::LoadOptions load;
  load.faces = kind == env::EnvKind::kDcs;
  load.scenes = kind == env::EnvKind::kDcs ? data::ScenePoses::kNone : data::ScenePoses::kCcs;
  auto dataset = data::LoadHpid(a.data, persons, load);
  if (!dataset.ok()) return dataset.status().WithContext(a.split + " split (--data, --persons)");
  env::EnvDataOptions prep;
  prep.dcs = load.faces;
  prep.ccs = kind != env::EnvKind::kDcs;
  CAMRL_ASSIGN_OR_RETURN(std::shared_ptr<const env::EnvData> data, env::PrepareEnvData(*dataset, prep));
  dataset = Status(StatusCode::kCancelled, "released");
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> environment, env::MakeEnv(kind, data));

  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) return UnavailableError(a.out + ": cannot create the output directory (" + ec.message() + ")");

  for (int k = 0; k < a.episodes; ++k) {
    CAMRL_ASSIGN_OR_RETURN(render::EpisodeRecord record,
                           render::RecordEpisode(*environment, *data, *agent, a.seed, k));
    const env::EnvState& last = record.steps.back().state;
    char summary[160];
    if (kind == env::EnvKind::kDcs) {
      std::snprintf(summary, sizeof summary, "final tilt %+d pan %+d", last.tilt, last.pan);
    } else {
      std::snprintf(summary, sizeof summary, "final position error %.0f px, zoom error %d px",
                    std::abs(last.cx - last.fx) + std::abs(last.cy - last.fy),
                    std::abs(last.z - env::kCcsTargetZoom));
    }
    render::PictureOptions pictures = a.pictures;
    pictures.title = std::string(env::EnvKindName(kind)) + "  agent " + agent->name() + "  person " +
                     std::to_string(record.person) + " series " + std::to_string(record.series) +
                     "  episode " + std::to_string(k) + " (seed " + std::to_string(a.seed) + ")  " +
                     summary;
    const std::string stem = EpisodeStem(a, k);
    const cv::Mat strip = render::DrawEpisodeStrip(record, pictures);
    CAMRL_RETURN_IF_ERROR(render::WritePng(stem + ".png", strip));
    std::printf("episode %d  person %d series %d  %s\n  %s.png  (%dx%d, %zu states)\n", k, record.person,
                record.series, summary, stem.c_str(), strip.cols, strip.rows, record.steps.size());
    if (kind != env::EnvKind::kDcs) {
      CAMRL_RETURN_IF_ERROR(render::WritePng(stem + "_frame.png", render::DrawCcsOverview(record)));
      std::printf("  %s_frame.png  (512x512 frame, start/final windows and path)\n", stem.c_str());
    }
    CAMRL_RETURN_IF_ERROR(render::WriteEpisodeCsv(record, stem + ".csv"));
    std::printf("  %s.csv  (the state, action and error of every step)\n", stem.c_str());
    const std::string video = stem + "." + a.video_ext;
    CAMRL_RETURN_IF_ERROR(render::WriteEpisodeVideo(record, video, pictures));
    const cv::Size vs = render::VideoFrameSize(kind);
    std::printf("  %s  (%zu frames %dx%d at %.0f fps)\n", video.c_str(), record.steps.size(), vs.width,
                vs.height, pictures.video_fps);
    std::fflush(stdout);
  }
  return Status::Ok();
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  env::AgentRegistry registry;
  agents::AddAllAgents(&registry);
  CLI::App* cmd = app.add_subcommand(
      "render", "Pictures of an agent's control sequences (paper Figs. 5-7): per episode a PNG strip "
                "of the observations with action and error, a CCS frame overview, and a video");
  cmd->footer("Episode k starts from the initial state of episode k of `camrl eval --seed S`.\n"
              "Writes OUT/episode_NNN.png, OUT/episode_NNN_frame.png (CCS), OUT/episode_NNN.avi and\n"
              "OUT/episode_NNN.csv (state, action, error per step).\n"
              "Agents (--agent; default: the one --checkpoint holds, on the env it was trained on):\n" +
              registry.Help());
  cmd->add_option("--env", args->env, "dcs | ccs | ccs-cont (default: the checkpoint's, else dcs)");
  cmd->add_option("--checkpoint", args->checkpoint, "trained agent: a run's best.ckpt or ckpt-<step>.pb");
  cmd->add_option("--model", args->model, "trained agent exported by camrl export (agent onnx, OpenCV DNN)");
  cmd->add_option("--network", args->network,
                  "dqn/ddpg: which network of the checkpoint: online | target | ema (default: the "
                  "one it names, i.e. the one model selection evaluated)");
  cmd->add_option("--agent", args->agent, "agent name instead of the checkpoint's default (see below)");
  cmd->add_option("--episodes", args->episodes, "episodes to draw")->capture_default_str();
  cmd->add_option("--out", args->out, "output directory (created)")->required();
  cmd->add_option("--data", args->data, "HPID-layout data directory (real, or `camrl dataset synth`)")
      ->required();
  cmd->add_flag("--synthetic", args->synthetic,
                "if --data holds none of the split's persons, write the synthetic set there first");
  CLI::Option* split =
      cmd->add_option("--split", args->split, "train (persons 01-10) | test (11-15)")->capture_default_str();
  cmd->add_option("--persons", args->persons, "persons instead of the split's, e.g. 1-3 or 11,12")->excludes(split);
  cmd->add_option("--seed", args->seed, "seed of the initial states (as camrl eval)")->capture_default_str();
  cmd->add_option("--steps-per-strip", args->pictures.steps_per_strip, "tiles per row of the strip")
      ->capture_default_str();
  cmd->add_option("--tile", args->pictures.tile_side, "pixels per observation tile (64x64 upscaled)")
      ->capture_default_str();
  cmd->add_option("--fps", args->pictures.video_fps, "frames (steps) per second of the video")
      ->capture_default_str();
  cmd->add_option("--video", args->video_ext, "video container: avi (Motion-JPEG) | mp4 (MPEG-4)")
      ->capture_default_str();
  cmd->callback([args, cmd] {
    args->env_given = cmd->count("--env") > 0;
    ExitOnError("render", RunRender(*args));
  });
}

}  // namespace camrl::cli
