// `camrl control`: a trained camera agent (CCS: DQN discrete or DDPG continuous) framing
// the person in a real video file (camera_control.h says how frames become observations).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli/commands.h"
#include "common/env/agent.h"
#include "tools/agents/agents.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/onnx/onnx_model.h"
#include "tools/render/camera_control.h"
#include "tools/render/clip_suite.h"
#include "tools/render/image_files.h"

namespace camrl::cli {
namespace {

struct ControlArgs {
  std::string checkpoint;
  std::string model;  // an exported agent (camrl export) instead of a checkpoint
  std::string agent;  // "stay" (a baseline), else from the checkpoint or model
  bool env_given = false;
  std::string env = "ccs-cont";  // only with --agent stay
  std::string video;
  std::string out;
  std::string start_window;
  std::string truth;  // a clip's truth.csv
  std::string suite;  // a directory of clips (camrl clips)
  render::ControlOptions options;
};

constexpr char kNeedCamera[] =
    "camrl control needs a camera checkpoint: DQN trained on ccs (7 actions) or DDPG trained on "
    "ccs-cont (e.g. runs/NAME/best.ckpt of deploy/configs/ccs_hint.pbtxt or ccs_cont_hint.pbtxt)";

constexpr char kNeedCameraModel[] =
    "camrl control needs a camera model: camrl export of a ccs (DQN) or ccs-cont (DDPG) checkpoint";

// The "onnx" agent of an exported model and the CCS kind it acts on, from its metadata.
StatusOr<std::unique_ptr<env::Agent>> LoadCameraModel(const ControlArgs& a, const env::AgentRegistry& registry,
                                                      env::EnvKind* kind) {
  if (!a.agent.empty() || !a.checkpoint.empty()) {
    return InvalidArgumentError("give one of --model, --checkpoint or --agent stay");
  }
  if (a.env_given) return InvalidArgumentError("--env goes with --agent stay or oracle; a model knows its own env");
  CAMRL_ASSIGN_OR_RETURN(onnx_model::OnnxModelInfo info, onnx_model::ReadOnnxModelInfo(a.model));
  if (info.kind == env::EnvKind::kDcs) {
    return InvalidArgumentError(a.model + ": a dcs (drone) model; " + kNeedCameraModel);
  }
  *kind = info.kind;
  env::AgentArgs args;
  args.kind = info.kind;
  args.model = a.model;
  return registry.Create("onnx", args);
}

// The agent and the CCS kind it acts on, from the checkpoint's algorithm and network (or the
// model's metadata).
StatusOr<std::unique_ptr<env::Agent>> LoadCameraAgent(const ControlArgs& a, env::EnvKind* kind) {
  env::AgentRegistry registry;
  agents::AddAllAgents(&registry);
  if (!a.model.empty()) return LoadCameraModel(a, registry, kind);
  env::AgentArgs args;
  if (a.checkpoint.empty()) {
    if (a.agent != "stay" && a.agent != "oracle") {
      return InvalidArgumentError(
          "give --checkpoint FILE or --model FILE.onnx (or --agent stay for the baseline, --agent oracle with --truth "
          "or --suite)");
    }
    if (a.agent == "oracle" && a.truth.empty() && a.suite.empty()) {
      return InvalidArgumentError("--agent oracle steers by the true face position: give --truth FILE or --suite DIR");
    }
    CAMRL_ASSIGN_OR_RETURN(*kind, env::ParseEnvKind(a.env));
    if (*kind == env::EnvKind::kDcs) return InvalidArgumentError("--env must be ccs or ccs-cont");
    args.kind = *kind;
    return registry.Create(a.agent, args);
  }
  if (!a.agent.empty()) return InvalidArgumentError("give either --checkpoint or --agent stay, not both");
  if (a.env_given) {
    return InvalidArgumentError("--env goes with --agent stay or oracle; a checkpoint knows its own env");
  }
  CAMRL_ASSIGN_OR_RETURN(nn::LearnerState state, checkpoint::LoadCheckpointFile(a.checkpoint));
  std::string name;
  if (state.algorithm == "ddpg") {
    *kind = env::EnvKind::kCcsCont;
    name = "ddpg";
  } else if (state.algorithm == "ddqn") {
    *kind = env::EnvKind::kCcs;
    name = "dqn";
  } else {
    return InvalidArgumentError(a.checkpoint + ": a '" + state.algorithm + "' checkpoint; " + kNeedCamera);
  }
  args.kind = *kind;
  args.checkpoint = a.checkpoint;
  auto agent = registry.Create(name, args);
  if (!agent.ok()) {
    // The one way a ddqn/ddpg checkpoint fails here after loading: its network has another
    // action count, i.e. it is a drone (DCS, 5 actions) agent.
    return InvalidArgumentError(agent.status().message() + "; " + kNeedCamera);
  }
  return agent;
}

Status ParseStartWindow(const std::string& text, render::ControlOptions* o) {
  if (text.empty()) return Status::Ok();
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  int cx, cy, z;
  if (!(in >> cx >> c1 >> cy >> c2 >> z) || c1 != ',' || c2 != ',' || !in.eof()) {
    return InvalidArgumentError("--start-window '" + text + "': expected cx,cy,z in 512x512 frame "
                                "pixels, e.g. 256,256,192");
  }
  o->start_cx = cx;
  o->start_cy = cy;
  o->start_z = z;
  return Status::Ok();
}

std::string ScoreCells(const render::TrackScore& s) {
  char cell[96];
  std::snprintf(cell, sizeof cell, "%.1f | %.2f | %.1f", s.position_px, s.position_widths, s.zoom_px);
  return cell;
}

// Every clip of DIR (its subdirectories with clip.avi and truth.csv, by name): the agent and
// Stay, one table row per clip.
Status RunSuite(const ControlArgs& a, env::EnvKind kind, env::Agent& agent) {
  namespace fs = std::filesystem;
  std::vector<fs::path> clips;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(a.suite, ec)) {
    if (fs::is_regular_file(entry.path() / "clip.avi") && fs::is_regular_file(entry.path() / "truth.csv")) {
      clips.push_back(entry.path());
    }
  }
  if (ec) return NotFoundError(a.suite + ": cannot list the suite directory (" + ec.message() + ")");
  if (clips.empty()) {
    return NotFoundError(a.suite + ": no clips (subdirectories with clip.avi and truth.csv; write them with camrl clips)");
  }
  std::sort(clips.begin(), clips.end());
  std::unique_ptr<env::Agent> stay = env::MakeStayAgent();
  std::printf("control --suite %s: agent %s (%s) and stay, %zu clips\n", a.suite.c_str(), agent.name().c_str(),
              env::EnvKindName(kind), clips.size());
  std::printf("median per clip: position |dx|+|dy| in video px and in face widths; zoom |z - 96| in CCS frame px\n\n");
  std::printf("| clip | frames | %s position px | face widths | zoom px | stay position px | face widths | zoom px |\n",
              agent.name().c_str());
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<double> column[6];
  for (const fs::path& clip : clips) {
    CAMRL_ASSIGN_OR_RETURN(std::vector<render::FaceTruth> truth, render::ReadTruthCsv((clip / "truth.csv").string()));
    render::ControlOptions o = a.options;
    o.truth = &truth;
    o.track_csv.clear();
    render::TrackScore score[2];
    env::Agent* agents[2] = {&agent, stay.get()};
    for (int k = 0; k < 2; ++k) {
      CAMRL_ASSIGN_OR_RETURN(render::ControlResult r,
                             render::ControlVideo(kind, *agents[k], (clip / "clip.avi").string(), "", o));
      std::vector<render::FaceTruth> head(truth.begin(), truth.begin() + r.frames);
      CAMRL_ASSIGN_OR_RETURN(score[k], render::ScoreTrack(r.track, head));
    }
    for (int k = 0; k < 2; ++k) {
      column[3 * k].push_back(score[k].position_px);
      column[3 * k + 1].push_back(score[k].position_widths);
      column[3 * k + 2].push_back(score[k].zoom_px);
    }
    std::printf("| %s | %d | %s | %s |\n", clip.filename().string().c_str(), score[0].frames,
                ScoreCells(score[0]).c_str(), ScoreCells(score[1]).c_str());
    std::fflush(stdout);
  }
  render::TrackScore median[2];
  for (int k = 0; k < 2; ++k) {
    for (int c = 0; c < 3; ++c) {
      std::vector<double>& v = column[3 * k + c];
      std::sort(v.begin(), v.end());
      const double m = v.size() % 2 == 1 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
      (c == 0 ? median[k].position_px : c == 1 ? median[k].position_widths : median[k].zoom_px) = m;
    }
  }
  std::printf("| median of the clips | | %s | %s |\n", ScoreCells(median[0]).c_str(), ScoreCells(median[1]).c_str());
  return Status::Ok();
}

Status RunControl(ControlArgs a) {
  render::QuietOpenCvLogging();
  CAMRL_RETURN_IF_ERROR(ParseStartWindow(a.start_window, &a.options));
  if (!a.suite.empty()) {
    if (!a.video.empty() || !a.out.empty() || !a.truth.empty() || !a.options.track_csv.empty()) {
      return InvalidArgumentError("--suite runs every clip of its directory and writes no video: leave out "
                                  "--video, --out, --truth and --track");
    }
  } else if (a.video.empty() || a.out.empty()) {
    return InvalidArgumentError("give --video IN and --out OUT (or --suite DIR)");
  }
  env::EnvKind kind = env::EnvKind::kCcs;
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<env::Agent> agent, LoadCameraAgent(a, &kind));
  if (!a.suite.empty()) return RunSuite(a, kind, *agent);
  std::vector<render::FaceTruth> truth;
  if (!a.truth.empty()) {
    CAMRL_ASSIGN_OR_RETURN(truth, render::ReadTruthCsv(a.truth));
    a.options.truth = &truth;
  }
  CAMRL_ASSIGN_OR_RETURN(render::ControlResult r,
                         render::ControlVideo(kind, *agent, a.video, a.out, a.options));
  const render::Letterbox& b = r.letterbox;
  std::printf("control: agent %s (%s) on %s: %dx%d at %.1f fps, letterboxed to 512x512 "
              "(scale %.3f, offset %d,%d)\n",
              agent->name().c_str(), env::EnvKindName(kind), a.video.c_str(), r.video_width,
              r.video_height, r.video_fps, b.scale, b.offset_x, b.offset_y);
  const render::WindowAtFrame& last = r.track.back();
  std::printf("control: final window (%d, %d) z %d in the 512x512 frame = centre (%.0f, %.0f) "
              "half-size %.0f in video pixels\n",
              last.cx, last.cy, last.z, last.video_cx, last.video_cy, last.video_half);
  std::printf("control: %d frames, %d agent steps in %.2f s: %.1f frames/s end to end "
              "(decode, letterbox, agent, drawing, encoding); agent alone %.0f steps/s\n",
              r.frames, r.agent_steps, r.total_seconds, r.frames / r.total_seconds,
              r.agent_seconds > 0 ? r.agent_steps / r.agent_seconds : 0.0);
  if (!truth.empty()) {
    std::vector<render::FaceTruth> head(truth.begin(), truth.begin() + r.frames);
    CAMRL_ASSIGN_OR_RETURN(render::TrackScore score, render::ScoreTrack(r.track, head));
    std::printf("control: against %s, median over %d frames: position error %.1f px (%.2f face widths), "
                "zoom error %.1f px (|z - 96| in the 512x512 frame)\n",
                a.truth.c_str(), score.frames, score.position_px, score.position_widths, score.zoom_px);
  }
  std::printf("control: wrote %s%s%s\n", a.out.c_str(), a.options.track_csv.empty() ? "" : " and ",
              a.options.track_csv.c_str());
  std::fflush(stdout);
  return Status::Ok();
}

}  // namespace

void AddControlCommand(CLI::App& app) {
  auto args = std::make_shared<ControlArgs>();
  CLI::App* cmd = app.add_subcommand(
      "control", "Run a trained camera agent (CCS: dqn or ddpg checkpoint) on a video file: the agent "
                 "moves and zooms its crop window; OUT shows the frame with the window next to the close-up");
  cmd->footer(
      "Each video frame is scaled so its longer side is 512, centred in the CCS 512x512 frame and\n"
      "padded with the CCS background colour; the window is cropped and resized to 64x64 exactly as\n"
      "the simulator does, and moves as in CCS (discrete: 5 px / 10 px zoom steps; continuous: up\n"
      "to 20 px). The trained agents saw a 256x256 person picture inside that frame: faces of a\n"
      "similar size (about 60-90 px wide after letterboxing) are what they know.\n"
      "Errors against a clip's truth: position |cx - fx| + |cy - fy| in video pixels (and divided by the\n"
      "face width), zoom |z - 96| in 512x512 frame pixels (the paper's target half-size), medians over\n"
      "the frames.");
  cmd->add_option("--checkpoint", args->checkpoint, "camera agent: best.ckpt of a ccs (DQN) or ccs-cont (DDPG) run");
  cmd->add_option("--model", args->model,
                  "camera agent exported by camrl export (ccs or ccs-cont), run by OpenCV DNN (instead of "
                  "--checkpoint)");
  cmd->add_option("--agent", args->agent,
                  "stay: the baseline that never moves; oracle: steers by the true face (with --truth or --suite); "
                  "instead of --checkpoint");
  cmd->add_option("--env", args->env, "with --agent stay or oracle: ccs | ccs-cont")->capture_default_str();
  cmd->add_option("--video", args->video, "input video file (anything OpenCV reads)");
  cmd->add_option("--out", args->out, "output video: .avi (Motion-JPEG) or .mp4 (MPEG-4)");
  cmd->add_option("--truth", args->truth,
                  "the clip's truth.csv (camrl clips): print the median position and zoom errors, and add them "
                  "to --track");
  cmd->add_option("--suite", args->suite,
                  "a directory of clips (camrl clips): run the agent and Stay on every clip and print a table of "
                  "their median errors (instead of --video, --out)");
  cmd->add_option("--start-window", args->start_window,
                  "initial window cx,cy,z in 512x512 frame pixels (default 256,256,192: widest view)");
  cmd->add_option("--actions-per-frame", args->options.actions_per_frame, "agent actions per video frame")
      ->capture_default_str();
  cmd->add_option("--max-frames", args->options.max_frames, "stop after N frames (0: all)")
      ->capture_default_str();
  cmd->add_option("--track", args->options.track_csv,
                  "CSV file of the window per frame (frame pixels and video pixels)");
  cmd->callback([args, cmd] {
    args->env_given = cmd->count("--env") > 0;
    ExitOnError("control", RunControl(*args));
  });
}

}  // namespace camrl::cli
