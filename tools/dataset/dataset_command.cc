// `camrl dataset synth|sheet`: write the synthetic HPID, draw a person's contact sheet.
#include <chrono>
#include <cstdio>
#include <memory>

#include "common/cli/commands.h"
#include "common/cli/progress.h"
#include "common/data/contact_sheet.h"
#include "common/data/dataset.h"
#include "common/data/synth.h"

namespace camrl::cli {
namespace {

struct SynthArgs {
  std::string out;
  data::SynthOptions options;
};

Status RunSynth(const SynthArgs& args) {
  auto t0 = std::chrono::steady_clock::now();
  ProgressOptions progress;
  progress.unit = "images";
  ProgressBar bar("dataset synth", args.options.persons * 186.0, progress);
  data::SynthOptions options = args.options;
  options.on_progress = [&bar](int done, int) { bar.Update(done); };
  Status written = data::WriteSyntheticHpid(args.out, options);
  if (written.ok()) bar.set_done(args.options.persons * 186.0);  // the other threads' last images
  bar.Finish(written.ok() ? "done" : "failed");
  CAMRL_RETURN_IF_ERROR(written);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("wrote %d persons x 2 series x 93 poses (%d images) to %s in %.1f s (seed %llu)\n",
              args.options.persons, args.options.persons * 186, args.out.c_str(), s,
              static_cast<unsigned long long>(args.options.seed));
  return Status::Ok();
}

struct SheetArgs {
  std::string data;
  int person = 1;
  std::string out;
  data::ContactSheetOptions options;
};

}  // namespace

void AddDatasetCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("dataset", "Write the synthetic data set or draw a contact sheet");
  cmd->require_subcommand(1);

  auto synth = std::make_shared<SynthArgs>();
  CLI::App* s = cmd->add_subcommand(
      "synth", "Write a synthetic Head Pose Image Database (same layout as HPID, read by the same loader)");
  s->add_option("--out", synth->out, "output directory (PersonNN folders are created in it)")->required();
  s->add_option("--persons", synth->options.persons, "persons 01..N to write (1..15)")
      ->capture_default_str();
  s->add_option("--seed", synth->options.seed, "identity seed")->capture_default_str();
  s->add_option("--threads", synth->options.threads, "rendering threads")->capture_default_str();
  s->callback([synth] { ExitOnError("dataset synth", RunSynth(*synth)); });

  auto sheet = std::make_shared<SheetArgs>();
  CLI::App* c = cmd->add_subcommand("sheet", "Draw one person's 93 poses (with face boxes) as a PNG contact sheet");
  c->add_option("--data", sheet->data, "HPID-layout directory")->required();
  c->add_option("--person", sheet->person, "person number 1..15")->required();
  c->add_option("--out", sheet->out, "output PNG file")->required();
  c->add_option("--series", sheet->options.series, "series 1 or 2")->capture_default_str();
  c->add_option("--thumb-width", sheet->options.thumb_width, "width of each image")->capture_default_str();
  c->callback([sheet] {
    ExitOnError("dataset sheet",
                data::WriteContactSheet(sheet->data, sheet->person, sheet->out, sheet->options));
    std::printf("wrote %s\n", sheet->out.c_str());
  });
}

}  // namespace camrl::cli
