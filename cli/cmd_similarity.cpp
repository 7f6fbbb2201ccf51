// lost3dsg similarity A B | --label X --label Y [--colour ..] [--material ..] [--description ..]
//                     [--profile NAME] [--config FILE] [--json]
// The Lost Similarity Function of two attribute sets, every component with its similarity,
// renormalised weight and state, as the scene update computes it (docs/similarity.md).
#include <algorithm>
#include <array>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <stdexcept>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/tracking/similarity_models.h"

namespace lost3dsg::cli {

namespace {

using nlohmann::json;

// One side of the comparison; "" is a missing attribute.
struct Side {
  std::string label;
  std::string colour;
  std::string material;
  std::string description;
};

// The attributes in LsfPart order: their key in a JSON object, their options, their place.
struct Field {
  const char* key;
  const char* options;
  std::string Side::*member;
};
constexpr std::array<Field, 4> kFields = {{{"label", "--label", &Side::label},
                                           {"color", "--colour,--color", &Side::colour},
                                           {"material", "--material", &Side::material},
                                           {"description", "--description", &Side::description}}};

// Widest A or B column of the table; longer texts are cut.
constexpr std::size_t kMaxColumn = 40;

struct SimilarityArgs {
  std::string a;
  std::string b;
  std::array<std::vector<std::string>, kFields.size()> pairs;  // the pair form, per kFields
  ProfileOptions profile;
  bool json = false;
};

// A command line that cannot be read: exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Side parse_side(const std::string& text, const std::string& name) {
  json object;
  try {
    object = json::parse(text);
  } catch (const json::parse_error& error) {
    throw UsageError("argument " + name + " is not valid JSON: " + error.what());
  }
  if (!object.is_object()) {
    throw UsageError("argument " + name + " must be a JSON object such as " +
                     R"({"label": "mug", "color": "red"}, not )" + object.type_name());
  }
  Side side;
  for (const auto& [key, value] : object.items()) {
    const std::string field_key = key == "colour" ? "color" : key;
    const Field* field = nullptr;
    for (const Field& f : kFields) {
      if (field_key == f.key) field = &f;
    }
    if (field == nullptr) {
      throw UsageError("argument " + name + ": unknown key \"" + key +
                       "\" (expected label, color, material, description)");
    }
    if (value.is_null()) continue;
    if (!value.is_string()) {
      throw UsageError("argument " + name + ": \"" + key + "\" must be a string, not " +
                       value.type_name());
    }
    side.*field->member = value.get<std::string>();
  }
  return side;
}

std::array<Side, 2> sides_of(const SimilarityArgs& args) {
  bool any_pair = false;
  for (const auto& values : args.pairs) any_pair = any_pair || !values.empty();
  if (args.a.empty() != args.b.empty()) throw UsageError("give both A and B");
  if (!args.a.empty()) {
    if (any_pair) throw UsageError("give A and B as JSON or as option pairs, not both");
    return {parse_side(args.a, "A"), parse_side(args.b, "B")};
  }
  if (!any_pair) throw UsageError("nothing to compare: give A and B, or option pairs (--help)");
  std::array<Side, 2> sides;
  for (std::size_t i = 0; i < kFields.size(); ++i) {
    const std::vector<std::string>& values = args.pairs[i];
    if (values.empty()) continue;
    if (values.size() != 2) {
      throw UsageError(std::string("--") + kFields[i].key +
                       " takes two values, for A and B (given " + std::to_string(values.size()) +
                       ")");
    }
    sides[0].*kFields[i].member = values[0];
    sides[1].*kFields[i].member = values[1];
  }
  return sides;
}

LsfComponents compare(const std::array<Side, 2>& sides, const UpdateConfig& config,
                      const LsfOptions& options) {
  SimilarityModels models = SimilarityModels::from_config(config.models);
  // A description is embedded unless it is missing and missing attributes drop out; the paper's
  // semantics embed "unknown" like any text, and score an absent description 0.
  std::vector<std::string> texts;
  std::array<std::optional<std::size_t>, 2> text_of;  // per side: its index in `texts`
  for (std::size_t s = 0; s < sides.size(); ++s) {
    const std::string& description = sides[s].description;
    if (description.empty() || (options.missing_drops_out && is_missing_attribute(description))) {
      continue;
    }
    text_of[s] = texts.size();
    texts.push_back(description);
  }
  std::vector<std::vector<float>> vectors;
  if (!texts.empty() && models.sentences() != nullptr) vectors = models.sentences()->embed(texts);
  std::array<LsfAttributes, 2> attributes;
  for (std::size_t s = 0; s < sides.size(); ++s) {
    std::span<const float> description;
    if (text_of[s] && *text_of[s] < vectors.size()) description = vectors[*text_of[s]];
    attributes[s] = encode_attributes(sides[s].label, sides[s].colour, sides[s].material,
                                      description, models.lexicon());
  }
  return lsf(attributes[0], attributes[1], options);
}

json side_json(const Side& side) {
  json out = json::object();
  for (const Field& field : kFields) out[field.key] = side.*field.member;
  return out;
}

std::string number(std::optional<double> value) {
  if (!value) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", *value);
  return text;
}

// `text` for a table cell: "-" when missing, cut to kMaxColumn bytes (at a UTF-8 boundary).
std::string cell(const std::string& text) {
  if (text.empty()) return "-";
  if (text.size() <= kMaxColumn) return text;
  std::size_t end = kMaxColumn - 3;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;
  return text.substr(0, end) + "...";
}

void print_table(const std::array<Side, 2>& sides, const LsfComponents& c,
                 const UpdateConfig& config) {
  std::array<std::array<std::string, 2>, kFields.size()> cells;
  std::array<int, 2> width = {1, 1};
  for (std::size_t i = 0; i < kFields.size(); ++i) {
    for (std::size_t s = 0; s < sides.size(); ++s) {
      cells[i][s] = cell(sides[s].*kFields[i].member);
      width[s] = std::max(width[s], static_cast<int>(cells[i][s].size()));
    }
  }
  auto row = [&](const std::string& name, const std::string& a, const std::string& b,
                 const std::string& similarity, const std::string& weight,
                 const std::string& state) {
    std::string line(256, '\0');  // cells are at most kMaxColumn bytes
    const int length = std::snprintf(line.data(), line.size(), "%-11s  %-*s  %-*s  %10s  %6s  %s",
                                     name.c_str(), width[0], a.c_str(), width[1], b.c_str(),
                                     similarity.c_str(), weight.c_str(), state.c_str());
    line.resize(std::min(line.size() - 1, static_cast<std::size_t>(std::max(length, 0))));
    line.erase(line.find_last_not_of(' ') + 1);
    std::puts(line.c_str());
  };
  row("component", "A", "B", "similarity", "weight", "state");
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    const LsfComponents::Component& part = c.parts[i];
    row(std::string(kLsfPartNames[i]), cells[i][0], cells[i][1], number(part.similarity),
        number(part.weight), to_string(part.state));
  }
  row("total", "", "", number(c.total), "",
      c.total ? "" : "no evidence: every component dropped out");
  std::printf("profile %s, semantics %s, colour metric %s\n", config.profile.c_str(),
              std::string(to_string(config.lsf.semantics)).c_str(),
              std::string(to_string(config.lsf.colour_metric)).c_str());
}

json result_json(const std::array<Side, 2>& sides, const LsfComponents& c,
                 const UpdateConfig& config) {
  json components = json::object();
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    const LsfComponents::Component& part = c.parts[i];
    components[std::string(kLsfPartNames[i])] = {
        {"similarity", part.similarity ? json(*part.similarity) : json()},
        {"weight", part.weight},
        {"state", to_string(part.state)}};
  }
  return {{"profile", config.profile}, {"lsf_semantics", to_string(config.lsf.semantics)},
          {"a", side_json(sides[0])},  {"b", side_json(sides[1])},
          {"components", components},  {"total", c.total ? json(*c.total) : json()}};
}

int run_similarity(const SimilarityArgs& args) {
  std::array<Side, 2> sides;
  try {
    sides = sides_of(args);
  } catch (const UsageError& error) {
    std::fprintf(stderr, "lost3dsg: error: %s\n", error.what());
    return 2;
  }
  const UpdateConfig config = args.profile.load();
  const LsfComponents components = compare(sides, config, lsf_options(config.lsf));
  if (args.json) {
    std::cout << result_json(sides, components, config)
                     .dump(-1, ' ', false, json::error_handler_t::replace)
              << '\n';
  } else {
    print_table(sides, components, config);
  }
  return 0;
}

}  // namespace

void add_similarity_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<SimilarityArgs>();
  CLI::App* command = app.add_subcommand(
      "similarity", "Show the Lost Similarity Function of two objects, component by component");
  command->footer(
      "A and B are JSON objects with label, color (or colour), material and description;\n"
      "or give each attribute as a pair of options, the first for A, the second for B.\n"
      "Absent or \"unknown\" attributes are missing. Weights, semantics and the sentence model\n"
      "come from --profile and --config, as in ingest.\n"
      "Examples:\n"
      "  lost3dsg similarity '{\"label\": \"mug\", \"color\": \"red\"}' "
      "'{\"label\": \"cup\", \"color\": \"crimson\"}'\n"
      "  lost3dsg similarity --label mug --label cup --colour red --colour crimson --json");
  command->add_option("A", args->a, "the first object, as JSON");
  command->add_option("B", args->b, "the second object, as JSON");
  for (std::size_t i = 0; i < kFields.size(); ++i) {
    command->add_option(kFields[i].options, args->pairs[i],
                        std::string(kFields[i].key) + " of A, then of B");
  }
  command->add_flag("--json", args->json, "print JSON instead of a table");
  args->profile.add_to(*command);
  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_similarity(*args); }); });
}

}  // namespace lost3dsg::cli
