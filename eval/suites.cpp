// The building blocks both suites share (eval/suites.h).
#include "eval/suites.h"

#include <fstream>
#include <optional>
#include <stdexcept>

namespace lost3dsg::sim {

GeneratedRun generate_run(int level, std::uint64_t seed, const NoiseOptions& noise) {
  ScenarioOptions options;
  options.level = level;
  options.seed = seed;
  options.noise = noise;
  GeneratedRun out{generate_scenario(options), {}};
  out.stream = parse_stream(out.scenario.lines, out.scenario.name, {}, out.scenario.truth);
  return out;
}

int object_count(const Truth& truth) {
  int n = 0;
  for (const TruthObject& o : truth.objects) n += !o.support;
  return n;
}

void write_json_report(const nlohmann::json& report, const std::string& path) {
  if (path.empty()) return;
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << report.dump(1) << '\n';
  if (!file) throw std::runtime_error(path + ": cannot be written");
}

NoiseOptions suite_noise(const std::string& name) {
  const std::optional<NoiseOptions> noise = noise_preset(name);
  if (!noise) throw std::invalid_argument("no noise preset \"" + name + "\"");
  return *noise;
}

}  // namespace lost3dsg::sim
