#include "cli/options.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <cstdio>
#include <stdexcept>

namespace lost3dsg::cli {

void ProfileOptions::add_to(CLI::App& command) {
  command.add_option("--profile", profile, "scene update profile: default or paper")
      ->capture_default_str();
  command.add_option("--config", config_file, "JSON file overriding profile thresholds")
      ->check(CLI::ExistingFile);
}

UpdateConfig ProfileOptions::load() const { return UpdateConfig::load(profile, config_file); }

double parse_duration(const std::string& text, const std::string& option) {
  static constexpr std::pair<char, double> kUnits[] = {
      {'s', 1}, {'m', 60}, {'h', 3600}, {'d', 86400}, {'w', 604800}};
  const auto refuse = [&] {
    return std::runtime_error(option + ": '" + text +
                              "' is no duration (a number and s, m, h, d or w: 30d)");
  };
  if (text.size() < 2) throw refuse();
  for (const auto& [unit, seconds] : kUnits) {
    if (text.back() != unit) continue;
    const std::string number = text.substr(0, text.size() - 1);
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(number, &used);
    } catch (const std::exception&) {
      throw refuse();
    }
    if (used != number.size() || !std::isfinite(value) || value < 0) throw refuse();
    return value * seconds;
  }
  throw refuse();
}

void WaitOptions::add_to(CLI::App& command) {
  command
      .add_option("--wait", seconds,
                  "seconds to wait for another writer of DB to finish (default 0: refuse)")
      ->check(CLI::NonNegativeNumber);
}

WriterWait WaitOptions::writer_wait(const std::string& command, const std::string& db) const {
  return {seconds, [command, db](pid_t holder) {
            std::fprintf(stderr, "%s: %s: waiting for the writer pid %lld\n", command.c_str(),
                         db.c_str(), static_cast<long long>(holder));
          }};
}

void RevisionOptions::add_to(CLI::App& command) {
  auto* seq =
      command.add_option("--at-seq", at_seq, "the scene right after the frame with this seq");
  auto* rev =
      command.add_option("--at-revision", at_revision, "the scene right after this revision");
  seq->excludes(rev);
}

std::int64_t RevisionOptions::resolve(Store& store) const {
  const std::int64_t head = store.head_revision();
  if (at_seq) {
    std::optional<std::int64_t> rev = store.revision_at_seq(*at_seq);
    if (!rev) throw std::runtime_error("no frame with seq <= " + std::to_string(*at_seq));
    return *rev;
  }
  if (at_revision) {
    if (*at_revision < 0 || *at_revision > head || !store.has_revision(*at_revision)) {
      throw std::runtime_error("revision " + std::to_string(*at_revision) +
                               " does not exist (revisions 0.." + std::to_string(head) + ")");
    }
    return *at_revision;
  }
  return head;
}

}  // namespace lost3dsg::cli
