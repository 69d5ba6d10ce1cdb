// `camrl eval`: the paper's evaluation protocol for one agent on one split.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "common/cli/commands.h"
#include "common/cli/progress.h"
#include "common/data/dataset.h"
#include "common/env/agent.h"
#include "tools/agents/agents.h"
#include "common/env/evaluate.h"

namespace camrl::cli {
namespace {

struct EvalArgs {
  std::string env = "dcs";
  std::string agent;  // empty: what --checkpoint holds, else stay
  std::string split = "train";
  std::string data;
  std::string persons_train = "01-10";
  std::string persons_test = "11-15";
  std::string persons_val;  // no default: the paper has no validation split
  std::string checkpoint;
  std::string network;
  std::string model;
  std::string reward = "hint";
  std::string face_centre = "box";
  env::EvalOptions options;
  bool json = false;
  // Options that only matter with some values of others: given explicitly where they have
  // no effect, they are refused rather than ignored.
  bool env_given = false;
  bool persons_train_given = false;
  bool persons_test_given = false;
  bool persons_val_given = false;
  bool face_centre_given = false;
  bool hint_terms_given = false;
};

// The agent to run and the kind it runs on: --agent as given, else the agent a checkpoint
// holds (its kind too, unless --env names the same one), else Stay.
Status ChooseAgent(const env::AgentRegistry& registry, EvalArgs* args, env::EnvKind* kind) {
  if (!args->agent.empty()) return Status::Ok();
  if (args->checkpoint.empty() && args->model.empty()) {
    args->agent = "stay";
    return Status::Ok();
  }
  CAMRL_ASSIGN_OR_RETURN(args->agent, registry.AgentOfFile(args->checkpoint, args->model, args->env_given, kind));
  return Status::Ok();
}

Status RefuseUnusedOptions(const EvalArgs& args, env::EnvKind kind) {
  // With --split val, --persons-train and --persons-test name the other splits, which the
  // validation persons must not overlap.
  if (args.persons_train_given && args.split != "train" && args.split != "val") {
    return InvalidArgumentError("--persons-train has no effect with --split " + args.split +
                                "; give --persons-" + args.split);
  }
  if (args.persons_test_given && args.split != "test" && args.split != "val") {
    return InvalidArgumentError("--persons-test has no effect with --split " + args.split +
                                "; give --persons-" + args.split);
  }
  if (args.persons_val_given && args.split != "val") {
    return InvalidArgumentError("--persons-val has no effect with --split " + args.split +
                                "; give --persons-" + args.split);
  }
  if (args.face_centre_given && kind == env::EnvKind::kDcs) {
    return InvalidArgumentError("--face-centre is the camera's goal in ccs and ccs-cont; dcs has none");
  }
  if (args.hint_terms_given && args.options.env.reward.kind != env::RewardKind::kHint) {
    return InvalidArgumentError("--a-p and --a-r are terms of the hint reward; --reward is " + args.reward);
  }
  return Status::Ok();
}

// The validation persons: given, and overlapping neither the test persons nor the train
// persons when those are given (by default they are 01-10, of which a validation split is
// usually a part, held out of data.train_persons).
StatusOr<std::vector<int>> ValPersons(const EvalArgs& args) {
  if (args.persons_val.empty()) {
    return InvalidArgumentError("--split val needs --persons-val LIST: the persons a run held out for model "
                                "selection (its config's data.val_persons)");
  }
  auto val = data::ParsePersonList(args.persons_val);
  if (!val.ok()) return val.status().WithContext("--persons-val");
  std::vector<std::pair<std::string, std::string>> others = {{"--persons-test", args.persons_test}};
  if (args.persons_train_given) others.push_back({"--persons-train", args.persons_train});
  for (const auto& [flag, list] : others) {
    auto other = data::ParsePersonList(list);
    if (!other.ok()) return other.status().WithContext(flag);
    std::vector<int> both;
    for (int p : *val) {
      if (std::find(other->begin(), other->end(), p) != other->end()) both.push_back(p);
    }
    if (!both.empty()) {
      return InvalidArgumentError("--persons-val: persons " + data::FormatPersonList(both) + " are also in " + flag);
    }
  }
  return val;
}

Status RunEval(EvalArgs args) {
  CAMRL_ASSIGN_OR_RETURN(env::EnvKind kind, env::ParseEnvKind(args.env));
  CAMRL_ASSIGN_OR_RETURN(args.options.env.reward.kind, env::ParseRewardKind(args.reward));
  CAMRL_RETURN_IF_ERROR(env::ValidateRewardOptions(args.options.env.reward));
  if (args.split != "train" && args.split != "val" && args.split != "test") {
    return InvalidArgumentError("--split must be train, val or test, got '" + args.split + "'");
  }
  StatusOr<std::vector<int>> persons = std::vector<int>();
  if (args.split == "val") {
    persons = ValPersons(args);
    CAMRL_RETURN_IF_ERROR(persons.status());
  } else {
    persons = data::ParsePersonList(args.split == "train" ? args.persons_train : args.persons_test);
    if (!persons.ok()) return persons.status().WithContext("--persons-" + args.split);
  }

  env::AgentRegistry registry;
  agents::AddAllAgents(&registry);
  CAMRL_RETURN_IF_ERROR(ChooseAgent(registry, &args, &kind));
  CAMRL_RETURN_IF_ERROR(RefuseUnusedOptions(args, kind));
  env::AgentArgs agent_args;
  agent_args.kind = kind;
  agent_args.checkpoint = args.checkpoint;
  agent_args.network = args.network;
  agent_args.model = args.model;
  agent_args.seed = args.options.seed;
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<env::Agent> agent, registry.Create(args.agent, agent_args));

  env::EnvDataOptions prep;
  prep.dcs = kind == env::EnvKind::kDcs;
  prep.ccs = !prep.dcs;
  auto centre = env::ParseFaceCentre(args.face_centre);
  if (!centre.ok()) return centre.status().WithContext("--face-centre");
  prep.face_centre = *centre;
  auto dataset = data::LoadHpid(args.data, *persons, env::LoadOptionsFor(prep));
  if (!dataset.ok()) return dataset.status().WithContext(args.split + " split");
  if (args.split == "val" && dataset->persons != *persons) {
    // A validation figure over fewer persons than asked would pass for the whole split.
    std::vector<int> missing;
    for (int p : *persons) {
      if (std::find(dataset->persons.begin(), dataset->persons.end(), p) == dataset->persons.end()) missing.push_back(p);
    }
    return NotFoundError("val split: persons " + data::FormatPersonList(missing) + " not found in " + args.data);
  }
  CAMRL_ASSIGN_OR_RETURN(std::shared_ptr<const env::EnvData> data, env::PrepareEnvData(*dataset, prep));
  dataset = Status(StatusCode::kCancelled, "released");  // the env data holds its own copy

  ProgressOptions progress;
  progress.unit = "episodes";
  ProgressBar bar("eval " + agent->name(), args.options.episodes, progress);
  args.options.on_progress = [&bar](double done, int) { bar.Update(done); };
  auto evaluated = env::Evaluate(kind, data, *agent, args.options);
  bar.Finish(evaluated.ok() ? "done" : "failed");
  CAMRL_ASSIGN_OR_RETURN(env::EvalResult result, std::move(evaluated));
  const std::string split = args.split + " (persons " + data::FormatPersonList(data->persons) + ")";
  std::printf("%s", env::EvalResultTable(result, split, agent->name()).c_str());
  if (args.json) std::printf("%s\n", env::EvalResultJson(result, args.split, agent->name()).c_str());
  std::fflush(stdout);
  return Status::Ok();
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  env::AgentRegistry registry;
  agents::AddAllAgents(&registry);
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate an agent with the paper's protocol (fixed initial states, greedy agent)");
  cmd->footer("Agents:\n" + registry.Help());
  cmd->add_option("--env", args->env, "dcs | ccs | ccs-cont (default: the checkpoint's, else dcs)");
  cmd->add_option("--agent", args->agent,
                  "agent name (see below; default: the one --checkpoint holds, else stay)");
  cmd->add_option("--checkpoint", args->checkpoint, "checkpoint file of a learned agent (picks the agent and env)");
  cmd->add_option("--network", args->network,
                  "dqn/ddpg: which network of the learner checkpoint to evaluate: online | target | "
                  "ema (default: the one the checkpoint names, i.e. the one model selection evaluated)");
  cmd->add_option("--model", args->model,
                  "an exported model (camrl export), run by OpenCV DNN (picks the agent onnx and its env)");
  cmd->add_option("--split", args->split, "train | val | test (val: the persons of --persons-val)")
      ->capture_default_str();
  cmd->add_option("--data", args->data, "HPID-layout data directory (`camrl dataset synth --out DIR` writes one)")
      ->required();
  cmd->add_option("--persons-train", args->persons_train, "persons of the train split")->capture_default_str();
  cmd->add_option("--persons-test", args->persons_test, "persons of the test split")->capture_default_str();
  cmd->add_option("--persons-val", args->persons_val,
                  "persons of the validation split (a run's data.val_persons; required with --split val, "
                  "and must not overlap --persons-test, nor --persons-train when given)");
  cmd->add_option("--episodes", args->options.episodes, "episodes (same initial states for every agent)")
      ->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "seed of the initial states")->capture_default_str();
  cmd->add_option("--batch", args->options.batch, "episodes stepped together (agent batch size)")
      ->capture_default_str();
  cmd->add_option("--reward", args->reward, "reward for the reported mean episode reward: plain | clipped | hint")
      ->capture_default_str();
  cmd->add_option("--e-thres", args->options.env.reward.e_thres, "reward error threshold")->capture_default_str();
  cmd->add_option("--a-p", args->options.env.reward.a_p, "hint penalty")->capture_default_str();
  cmd->add_option("--a-r", args->options.env.reward.a_r, "hint bonus")->capture_default_str();
  cmd->add_option("--face-centre", args->face_centre,
                  "ccs, ccs-cont: the camera's goal, box (the annotated box centre, fractional) | code (the "
                  "authors' whole-pixel centre); a run's config says env.face_centre")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON object as the last line of stdout");
  cmd->callback([args, cmd] {
    args->env_given = cmd->count("--env") > 0;
    args->persons_train_given = cmd->count("--persons-train") > 0;
    args->persons_test_given = cmd->count("--persons-test") > 0;
    args->persons_val_given = cmd->count("--persons-val") > 0;
    args->face_centre_given = cmd->count("--face-centre") > 0;
    args->hint_terms_given = cmd->count("--a-p") + cmd->count("--a-r") > 0;
    ExitOnError("eval", RunEval(*args));
  });
}

}  // namespace camrl::cli
