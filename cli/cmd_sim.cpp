// lost3dsg sim --level {1,2,3,4} --seed N --out DIR [noise options] [--rgbd [faults]]
// Writes DIR/frames.jsonl (docs/ingest-format.md) and DIR/truth.json (docs/evaluation.md).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "eval/scenario.h"

namespace lost3dsg::cli {

namespace {

struct SimArgs {
  sim::ScenarioOptions scenario;
  std::string noise = "default";
  std::string out;
  bool no_depth = false;
  // Overrides of the noise preset, applied when given.
  std::optional<double> miss_rate, false_rate, synonym_rate, color_variant_rate,
      material_variant_rate, paraphrase_rate, unknown_rate, wrong_color_rate, box_jitter,
      size_jitter, depth_noise, depth_dropout, min_visible;
};

// The noise options: each overrides its value of the preset.
void add_noise_options(CLI::App* command, SimArgs& args) {
  const auto rate = CLI::Range(0.0, 1.0);
  command->add_option("--miss-rate", args.miss_rate, "P(a visible instance is not detected)")
      ->check(rate);
  command
      ->add_option("--false-rate", args.false_rate,
                   "expected false detections per frame (truth null)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--synonym-rate", args.synonym_rate, "P(label synonym: cup for mug)")
      ->check(rate);
  command
      ->add_option("--color-variant-rate", args.color_variant_rate,
                   "P(colour variant: crimson for red)")
      ->check(rate);
  command
      ->add_option("--material-variant-rate", args.material_variant_rate,
                   "P(material variant: porcelain for ceramic)")
      ->check(rate);
  command->add_option("--paraphrase-rate", args.paraphrase_rate, "P(paraphrased description)")
      ->check(rate);
  command
      ->add_option("--unknown-rate", args.unknown_rate,
                   "P(failed attribute call: colour, material, description \"unknown\")")
      ->check(rate);
  command->add_option("--wrong-color-rate", args.wrong_color_rate, "P(colour of another family)")
      ->check(rate);
  command->add_option("--box-jitter", args.box_jitter, "sd of box centres, metres")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--size-jitter", args.size_jitter, "sd of box sizes, relative")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--depth-noise", args.depth_noise, "sd of depth cells, relative")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--depth-dropout", args.depth_dropout, "P(a depth cell reads 0)")
      ->check(rate);
  command
      ->add_option("--min-visible", args.min_visible,
                   "visible fraction of an instance needed to detect it")
      ->check(rate);
}

// Generates and writes the scenario; prints what it wrote.
int run_sim(const SimArgs& args) {
  sim::ScenarioOptions options = args.scenario;
  options.noise = *sim::noise_preset(args.noise);
  sim::NoiseOptions& n = options.noise;
  auto set = [](double& field, const std::optional<double>& value) {
    if (value) field = *value;
  };
  set(n.miss_rate, args.miss_rate);
  set(n.false_rate, args.false_rate);
  set(n.wording.synonym_rate, args.synonym_rate);
  set(n.wording.color_variant_rate, args.color_variant_rate);
  set(n.wording.material_variant_rate, args.material_variant_rate);
  set(n.wording.paraphrase_rate, args.paraphrase_rate);
  set(n.wording.unknown_rate, args.unknown_rate);
  set(n.wording.wrong_color_rate, args.wrong_color_rate);
  set(n.box_jitter, args.box_jitter);
  set(n.size_jitter, args.size_jitter);
  set(n.depth_noise, args.depth_noise);
  set(n.depth_dropout, args.depth_dropout);
  set(n.min_visible, args.min_visible);
  if (args.no_depth) options.depth_cols = options.depth_rows = 0;
  const sim::Scenario scenario =
      sim::generate_scenario(options, options.rgbd ? sim::png_sink(args.out) : sim::RgbdSink{});
  sim::write_scenario(scenario, args.out);
  std::size_t objects = 0;
  for (const sim::TruthObject& o : scenario.truth.objects) objects += o.support ? 0 : 1;
  std::cout << scenario.name << ": " << scenario.lines.size() - 1 << " frames, " << objects
            << " objects, " << scenario.truth.objects.size() - objects << " surfaces, "
            << scenario.truth.events.size() << " events -> " << args.out << '\n';
  return 0;
}

}  // namespace

void add_sim_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* command = app.add_subcommand(
      "sim", "Generate a scenario with ground truth: DIR/frames.jsonl and DIR/truth.json");
  command->footer(
      "Levels (docs/evaluation.md): 1 three objects that move and finally disappear; 2 about 21\n"
      "objects on five surfaces in two rooms; 3 a small, highly dynamic room (9 objects,\n"
      "14 moves, many unobserved); 4 a floor of ten rooms, 200+ objects, 2,000+ frames of a\n"
      "long day of tracking. The same level, seed and options give the same files.\n"
      "Noise presets: none, low, default, high; the rate options override the preset.\n"
      "Example: lost3dsg sim --level 2 --seed 7 --out /tmp/level2 --miss-rate 0.2");
  command->add_option("--level", args->scenario.level, "scenario level")
      ->required()
      ->check(CLI::Range(1, 4));
  command->add_option("--seed", args->scenario.seed, "random seed")->capture_default_str();
  command->add_option("--out", args->out, "output folder (created if missing)")->required();
  command->add_option("--noise", args->noise, "noise preset")
      ->check(CLI::IsMember({"none", "low", "default", "high"}))
      ->capture_default_str();
  add_noise_options(command, *args);
  command->add_option("--depth-cols", args->scenario.depth_cols, "depth grid columns")
      ->check(CLI::Range(1, 640))
      ->capture_default_str();
  command->add_option("--depth-rows", args->scenario.depth_rows, "depth grid rows")
      ->check(CLI::Range(1, 480))
      ->capture_default_str();
  command->add_flag("--no-depth", args->no_depth, "frames without depth grids");
  command->add_flag("--rgbd", args->scenario.rgbd,
                    "RGB-D frames: depth and colour PNGs (DIR/depth, DIR/rgb) and the objects as "
                    "instance masks (COCO RLE) instead of boxes");
  const auto pixels = CLI::NonNegativeNumber;
  command
      ->add_option("--mask-bleed", args->scenario.rgbd_faults.bleed_max,
                   "RGB-D: masks spill over their objects by up to this many pixels")
      ->check(pixels)
      ->capture_default_str();
  command
      ->add_option("--mask-bleed-min", args->scenario.rgbd_faults.bleed_min,
                   "RGB-D: ... by at least this many")
      ->check(pixels)
      ->capture_default_str();
  command
      ->add_option("--partial-mask-rate", args->scenario.rgbd_faults.partial_rate,
                   "RGB-D: P(a mask misses a side of its object)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  command
      ->add_option("--merged-mask-rate", args->scenario.rgbd_faults.merge_rate,
                   "RGB-D: P(a mask takes in a touching object)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  command->add_flag("--surfaces-in-map", args->scenario.surfaces_in_map,
                    "also list the supporting surfaces in the map line");
  command->add_option("--far", args->scenario.far, "camera range: far limit, metres")
      ->check(CLI::Range(0.5, 20.0))
      ->capture_default_str();

  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_sim(*args); }); });
}

}  // namespace lost3dsg::cli
