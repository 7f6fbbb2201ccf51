#include "eval/catalogue.h"

#include <algorithm>
#include <stdexcept>

namespace lost3dsg::sim {

namespace {

struct KindSpec {
  Wording labels;
  Eigen::Vector3d size;
  std::vector<std::string> colours;    //!< canonical colour names
  std::vector<std::string> materials;  //!< canonical material names
  std::vector<Wording> details;
  bool support = false;
};

int find(const std::vector<Wording>& families, const std::string& canonical) {
  for (std::size_t i = 0; i < families.size(); ++i)
    if (families[i].front() == canonical) return static_cast<int>(i);
  throw std::out_of_range("catalogue: no family named '" + canonical + "'");
}

// A data table: the readability-function-size limit is for logic.
Catalogue build() {  // NOLINT(readability-function-size)
  Catalogue c;
  c.colours = {
      {"red", "crimson", "dark red", "scarlet"},
      {"blue", "navy blue", "dark blue", "royal blue"},
      {"green", "dark green", "olive green", "forest green"},
      {"yellow", "golden yellow", "mustard yellow", "lemon yellow"},
      {"white", "off-white", "cream", "ivory"},
      {"black", "jet black", "charcoal", "dark"},
      {"grey", "gray", "light grey", "ash grey"},
      {"silver", "metallic silver", "chrome", "steel grey"},
      {"brown", "dark brown", "chocolate brown", "tan"},
      {"orange", "dark orange", "amber", "tangerine"},
      {"pink", "light pink", "hot pink", "rose"},
      {"purple", "violet", "lavender", "plum"},
      {"beige", "sand", "khaki", "light brown"},
  };
  c.materials = {
      {"ceramic", "porcelain", "stoneware"},
      {"metal", "steel", "stainless steel", "aluminium"},
      {"wood", "wooden", "oak", "pine"},
      {"plastic", "hard plastic", "polypropylene"},
      {"glass", "clear glass", "tempered glass"},
      {"paper", "cardboard", "paperboard"},
      {"fabric", "cloth", "cotton"},
      {"rubber", "silicone", "soft rubber"},
      {"leather", "faux leather", "suede"},
  };
  c.generic_details = {
      {"a barcode sticker on the bottom", "a small price label stuck on it",
       "a white sticker with a barcode"},
      {"scratches along one side", "a scratched surface on one side",
       "visible wear marks on its side"},
      {"a striped pattern", "horizontal stripes around it", "a pattern of thin stripes"},
      {"a polka dot pattern", "white dots all over it", "a dotted print"},
      {"a name written in black marker", "handwriting in marker on it",
       "a hand-written name label"},
      {"a small brand logo", "a printed manufacturer logo", "the logo of a brand printed on it"},
      {"a dent near the top", "a slight dent close to the top", "a dented upper part"},
      {"a faded finish", "sun-faded colours", "a worn and faded look"},
  };
  const std::vector<KindSpec> specs = {
      {{"mug", "cup", "coffee mug", "tea cup"},
       {0.09, 0.09, 0.10},
       {"white", "red", "blue", "black", "yellow", "green"},
       {"ceramic", "glass", "metal"},
       {{"a chipped rim", "a small chip on its rim", "a nick on the edge of the rim"},
        {"a cartoon cat printed on the side", "a printed cat cartoon", "a picture of a cat"},
        {"a university crest", "the crest of a university printed on it", "a college logo"},
        {"coffee stains inside", "brown coffee residue inside", "a stained interior"},
        {"a heart-shaped handle", "a handle shaped like a heart", "a heart handle"}}},
      {{"hammer", "claw hammer", "mallet"},
       {0.32, 0.11, 0.04},
       {"red", "black", "yellow", "brown"},
       {"wood", "metal", "rubber"},
       {{"a scratched steel head", "a steel head full of scratches", "a worn metal head"},
        {"a rubber grip", "a grip wrapped in rubber", "a rubberised handle"},
        {"a cracked handle", "a crack along the handle", "a split in the handle"}}},
      {{"book", "hardcover book", "novel", "textbook"},
       {0.24, 0.17, 0.04},
       {"red", "blue", "green", "black", "yellow", "white", "orange"},
       {"paper"},
       {{"a gold title on the spine", "gold lettering on the spine", "a spine with a gilded title"},
        {"a torn dust jacket", "a ripped cover sleeve", "a damaged dust jacket"},
        {"a bookmark sticking out", "a ribbon bookmark hanging out", "a bookmark between pages"},
        {"a picture of a lighthouse on the cover", "a lighthouse on its cover",
         "cover art showing a lighthouse"}}},
      {{"bottle", "water bottle", "drink bottle"},
       {0.07, 0.07, 0.24},
       {"blue", "green", "silver", "white", "pink"},
       {"plastic", "metal", "glass"},
       {{"a screw cap", "a screw-on lid", "a twist cap"},
        {"a sports logo", "the logo of a sports team", "a team emblem"},
        {"measurement marks on the side", "volume markings along its side", "a printed scale"}}},
      {{"bowl", "salad bowl", "dish"},
       {0.16, 0.16, 0.07},
       {"white", "blue", "green", "red"},
       {"ceramic", "glass", "wood", "plastic"},
       {{"a blue floral rim", "blue flowers around the rim", "a flowered edge in blue"},
        {"a speckled glaze", "a glaze with speckles", "a spotted glazed finish"}}},
      {{"plate", "dinner plate", "dish"},
       {0.25, 0.25, 0.02},
       {"white", "blue", "beige"},
       {"ceramic", "plastic"},
       {{"a gold rim", "a golden edge", "a thin gilded border"},
        {"crumbs on it", "leftover crumbs on top", "some food crumbs"}}},
      {{"remote control", "remote", "tv remote"},
       {0.18, 0.05, 0.02},
       {"black", "grey", "silver"},
       {"plastic"},
       {{"a red power button", "a red button at the top", "a power key in red"},
        {"a missing battery cover", "no battery lid at the back", "an open battery slot"}}},
      {{"phone", "smartphone", "mobile phone", "cell phone"},
       {0.15, 0.075, 0.01},
       {"black", "silver", "blue", "pink"},
       {"glass", "plastic", "metal"},
       {{"a cracked screen", "a crack across the screen", "a shattered display corner"},
        {"a case with a floral print", "a flowery phone case", "a cover printed with flowers"}}},
      {{"laptop", "notebook computer", "computer"},
       {0.34, 0.24, 0.02},
       {"silver", "black", "grey"},
       {"metal", "plastic"},
       {{"stickers on the lid", "a lid covered in stickers", "several stickers on its cover"},
        {"a glowing apple logo", "an illuminated logo on the lid", "a lit logo on its back"}}},
      {{"keyboard", "computer keyboard"},
       {0.44, 0.14, 0.03},
       {"black", "white", "grey"},
       {"plastic"},
       {{"a missing key", "one key missing", "a gap where a key should be"},
        {"backlit keys", "keys with a glowing backlight", "illuminated keys"}}},
      {{"scissors", "pair of scissors", "shears"},
       {0.20, 0.08, 0.015},
       {"red", "orange", "black"},
       {"metal", "plastic"},
       {{"orange handles", "handles in orange", "bright orange finger loops"},
        {"long pointed blades", "sharp long blades", "elongated blades"}}},
      {{"screwdriver", "flathead screwdriver", "phillips screwdriver"},
       {0.22, 0.035, 0.035},
       {"yellow", "red", "blue"},
       {"metal", "plastic"},
       {{"a magnetic tip", "a magnetised tip", "a tip that is magnetic"},
        {"a transparent handle", "a see-through handle", "a clear handle"}}},
      {{"apple", "fruit", "red apple"},
       {0.08, 0.08, 0.08},
       {"red", "green", "yellow"},
       {},
       {{"a leaf on the stem", "a small leaf on its stalk", "a stem with a leaf"},
        {"a bruise on one side", "a bruised spot", "a soft brown spot"}}},
      {{"banana", "bananas", "fruit"},
       {0.20, 0.06, 0.04},
       {"yellow", "green"},
       {},
       {{"brown spots", "a spotty brown peel", "freckled skin"},
        {"a sticker on the peel", "a fruit label stuck on it", "a brand sticker on the skin"}}},
      {{"cereal box", "box of cereal", "cereal"},
       {0.20, 0.07, 0.29},
       {"yellow", "red", "blue"},
       {"paper"},
       {{"a cartoon tiger on the front", "a tiger mascot printed on it", "a drawing of a tiger"},
        {"an open top flap", "its top flap open", "an unfolded lid"}}},
      {{"can", "soda can", "tin can", "drink can"},
       {0.066, 0.066, 0.12},
       {"red", "silver", "green", "blue"},
       {"metal"},
       {{"a pull tab opened", "an opened pull tab", "a popped tab"},
        {"a dent in the middle", "a crushed middle section", "a dented side"}}},
      {{"glass", "drinking glass", "tumbler"},
       {0.075, 0.075, 0.12},
       {"white", "blue", "green"},
       {"glass"},
       {{"an etched pattern", "engraved decorations", "etched lines on it"},
        {"water left inside", "some water at the bottom", "half full of water"}}},
      {{"teddy bear", "stuffed bear", "plush toy", "soft toy"},
       {0.20, 0.15, 0.28},
       {"brown", "beige", "white", "pink"},
       {"fabric"},
       {{"a red bow tie", "a bow tie in red", "a little red bow"},
        {"a missing eye", "one eye missing", "only one button eye"}}},
      {{"toy car", "model car", "car toy"},
       {0.14, 0.06, 0.05},
       {"red", "blue", "yellow", "green"},
       {"plastic", "metal"},
       {{"racing stripes", "two racing stripes on the hood", "sport stripes"},
        {"a missing wheel", "one wheel gone", "only three wheels"}}},
      {{"vase", "flower vase"},
       {0.12, 0.12, 0.25},
       {"blue", "white", "green", "red"},
       {"ceramic", "glass"},
       {{"dried flowers in it", "a bunch of dried flowers", "dry flowers inside"},
        {"a crack near the neck", "a hairline crack at the neck", "a cracked neck"}}},
      {{"plant pot", "flower pot", "potted plant", "pot"},
       {0.15, 0.15, 0.18},
       {"orange", "white", "green", "brown"},
       {"ceramic", "plastic"},
       {{"a small cactus", "a cactus planted in it", "a little cactus inside"},
        {"soil spilled around it", "some spilled soil at its base", "dirt around the pot"}}},
      {{"headphones", "headset", "earphones"},
       {0.18, 0.16, 0.08},
       {"black", "white", "red"},
       {"plastic", "leather"},
       {{"a tangled cable", "a cable all tangled up", "a knotted cord"},
        {"worn ear cushions", "ear pads that are worn out", "cracked ear cushions"}}},
      {{"wallet", "purse", "billfold"},
       {0.11, 0.09, 0.02},
       {"brown", "black", "red"},
       {"leather", "fabric"},
       {{"a zipper on the side", "a side zip", "a zip along one edge"},
        {"cards sticking out", "credit cards poking out", "cards visible inside"}}},
      {{"notebook", "notepad", "journal"},
       {0.21, 0.15, 0.015},
       {"black", "blue", "red", "green"},
       {"paper", "leather"},
       {{"a spiral binding", "a spiral-bound spine", "wire rings along one side"},
        {"an elastic band closure", "an elastic strap holding it shut",
         "an elastic closing band"}}},
      {{"spray bottle", "sprayer", "cleaning spray"},
       {0.09, 0.06, 0.26},
       {"blue", "green", "white", "orange"},
       {"plastic"},
       {{"a trigger nozzle", "a trigger sprayer on top", "a pump trigger"},
        {"a warning label", "a hazard label on the front", "a printed warning sign"}}},
      {{"sponge", "dish sponge", "scrub sponge"},
       {0.10, 0.07, 0.03},
       {"yellow", "green", "pink"},
       {"fabric", "rubber"},
       {{"a green scrubbing side", "a green abrasive layer", "a rough green top"},
        {"soap foam on it", "soapy foam on top", "traces of soap"}}},
      {{"towel", "dish towel", "tea towel", "cloth"},
       {0.30, 0.20, 0.04},
       {"white", "blue", "red", "yellow"},
       {"fabric"},
       {{"a checkered pattern", "a check print", "squares all over it"},
        {"frayed edges", "edges that are frayed", "loose threads on the border"}}},
      {{"pen holder", "pencil cup", "pen cup"},
       {0.08, 0.08, 0.11},
       {"black", "silver", "blue"},
       {"metal", "plastic"},
       {{"full of pencils", "many pencils in it", "a bunch of pens inside"},
        {"a mesh design", "a metal mesh pattern", "a perforated mesh body"}}},
      {{"lunch box", "food container", "tupperware"},
       {0.20, 0.14, 0.08},
       {"blue", "green", "pink", "white"},
       {"plastic"},
       {{"a clip lid", "a lid with clips", "snap-on lid clips"},
        {"a superhero print", "a superhero on the lid", "a comic hero picture"}}},
      {{"flashlight", "torch", "lamp"},
       {0.18, 0.04, 0.04},
       {"black", "silver", "yellow"},
       {"metal", "plastic"},
       {{"a wrist strap", "a strap for the wrist", "a lanyard loop"},
        {"a knurled grip", "a textured metal grip", "a ridged handle"}}},
      // Supporting surfaces.
      {{"table", "dining table", "kitchen table", "desk"},
       {1.4, 0.8, 0.75},
       {"brown", "white"},
       {"wood"},
       {{"four straight legs", "four legs", "a plain four-legged frame"}},
       true},
      {{"counter", "kitchen counter", "worktop", "countertop"},
       {2.4, 0.6, 0.9},
       {"white", "grey"},
       {"wood"},
       {{"cabinets underneath", "drawers below", "cupboards under it"}},
       true},
      {{"coffee table", "low table", "side table"},
       {1.0, 0.6, 0.45},
       {"brown", "black"},
       {"wood", "glass"},
       {{"a glass top", "a transparent top", "a glass surface"}},
       true},
      {{"desk", "work desk", "writing desk", "table"},
       {1.3, 0.7, 0.74},
       {"white", "brown"},
       {"wood", "metal"},
       {{"a drawer on the right", "a side drawer", "one drawer"}},
       true},
      {{"shelf", "shelving unit", "bookshelf", "cabinet"},
       {1.0, 0.4, 1.0},
       {"white", "brown"},
       {"wood"},
       {{"open compartments", "open shelves", "several open cubbies"}},
       true},
  };
  for (const KindSpec& spec : specs) {
    ObjectKind kind;
    kind.labels = spec.labels;
    kind.size = spec.size;
    kind.details = spec.details;
    kind.support = spec.support;
    for (const std::string& name : spec.colours) kind.colours.push_back(find(c.colours, name));
    for (const std::string& name : spec.materials)
      kind.materials.push_back(find(c.materials, name));
    c.kinds.push_back(std::move(kind));
  }
  return c;
}

const Wording& detail_wording(const Catalogue& c, const ObjectKind& kind, int detail) {
  const int own = static_cast<int>(kind.details.size());
  return detail < own ? kind.details[detail] : c.generic_details[detail - own];
}

// Fruit and the like have no material family; a VLM then says "organic".
// Like colour_phrase, draws the same number of values whatever `variant` is.
std::string material_word(const Catalogue& c, int material, bool variant, Random& random) {
  const std::size_t pick = random.index(3);
  if (material < 0) return "organic";
  const Wording& family = c.materials[material];
  return variant ? family[pick % family.size()] : family.front();
}

std::string colour_phrase(const Catalogue& c, const Appearance& look, bool variant,
                          Random& random) {
  auto word = [&](int colour) {
    const Wording& family = c.colours[colour];
    const std::size_t pick = random.index(family.size());
    return variant ? family[pick] : family.front();
  };
  std::string phrase = word(look.colour);
  const std::string second = word(look.colour2 >= 0 ? look.colour2 : look.colour);
  if (look.colour2 >= 0) phrase += " and " + second;
  return phrase;
}

std::string join_details(const std::vector<std::string>& details) {
  std::string out;
  for (std::size_t i = 0; i < details.size(); ++i) {
    if (i > 0) out += i + 1 == details.size() ? " and " : ", ";
    out += details[i];
  }
  return out;
}

// Description templates: {C} colour, {M} material, {L} label, {D} details.
const std::vector<std::string>& templates() {
  static const std::vector<std::string> all = {
      "{C} {M} {L} with {D}",
      "a {C} {L} made of {M}, with {D}",
      "{L} in {C} {M} featuring {D}",
      "a {M} {L}, {C}, that has {D}",
      "{C} {L} with {D}",
      "there is a {C} {L} showing {D}",
  };
  return all;
}

std::string fill(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
    text.replace(at, key.size(), value);
    at += value.size();
  }
  return text;
}

std::string describe(const std::string& templ, const std::string& colour,
                     const std::string& material, const std::string& label,
                     const std::string& details) {
  return fill(fill(fill(fill(templ, "{C}", colour), "{M}", material), "{L}", label), "{D}",
              details);
}

}  // namespace

int Catalogue::kind(const std::string& label) const {
  for (std::size_t i = 0; i < kinds.size(); ++i)
    if (kinds[i].labels.front() == label) return static_cast<int>(i);
  throw std::out_of_range("catalogue: no kind labelled '" + label + "'");
}

const Catalogue& catalogue() {
  static const Catalogue instance = build();
  return instance;
}

Attributes canonical_attributes(const Appearance& look) {
  const Catalogue& c = catalogue();
  const ObjectKind& kind = c.kinds[look.kind];
  Random unused(0);
  Attributes out;
  out.label = kind.labels.front();
  out.color = colour_phrase(c, look, false, unused);
  out.material = material_word(c, look.material, false, unused);
  std::vector<std::string> details;
  for (int d : look.details) details.push_back(detail_wording(c, kind, d).front());
  out.description =
      describe(templates().front(), out.color, out.material, out.label, join_details(details));
  return out;
}

Attributes vlm_attributes(const Appearance& look, const WordingNoise& noise, Random& random) {
  const Catalogue& c = catalogue();
  const ObjectKind& kind = c.kinds[look.kind];
  // Every draw happens whatever the rates, so that changing one rate keeps the others' draws.
  const bool synonym = random.chance(noise.synonym_rate);
  const std::size_t synonym_index =
      1 + random.index(std::max<std::size_t>(kind.labels.size(), 2) - 1);
  const bool colour_variant = random.chance(noise.color_variant_rate);
  const bool material_variant = random.chance(noise.material_variant_rate);
  const bool paraphrase = random.chance(noise.paraphrase_rate);
  const bool failed = random.chance(noise.unknown_rate);
  const bool wrong_colour = random.chance(noise.wrong_color_rate);
  const std::size_t wrong_colour_index = random.index(c.colours.size());

  Attributes out;
  out.label = synonym && kind.labels.size() > 1 ? kind.labels[synonym_index] : kind.labels.front();
  Appearance seen = look;
  if (wrong_colour && static_cast<int>(wrong_colour_index) != look.colour)
    seen.colour = static_cast<int>(wrong_colour_index);
  out.color = colour_phrase(c, seen, colour_variant, random);
  out.material = material_word(c, look.material, material_variant, random);

  std::vector<std::string> details;
  for (int d : look.details) {
    const Wording& wording = detail_wording(c, kind, d);
    const std::size_t pick = random.index(wording.size());
    details.push_back(paraphrase ? wording[pick] : wording.front());
  }
  std::vector<std::string> shuffled = details;
  random.shuffle(shuffled);
  if (paraphrase) details = shuffled;
  const std::size_t templ = random.index(templates().size());
  const std::size_t label_word = random.index(kind.labels.size());
  if (paraphrase) {
    out.description = describe(templates()[templ], out.color, out.material, kind.labels[label_word],
                               join_details(details));
  } else {
    out.description =
        describe(templates().front(), out.color, out.material, out.label, join_details(details));
  }
  if (failed) out.color = out.material = out.description = "unknown";
  return out;
}

Appearance random_appearance(int kind_index, int n_details, Random& random) {
  const Catalogue& c = catalogue();
  const ObjectKind& kind = c.kinds[kind_index];
  Appearance look;
  look.kind = kind_index;
  look.colour = random.pick(kind.colours);
  // Tools and toys are often two-tone; a second colour distinct from the first.
  if (!kind.support && random.chance(0.25)) {
    const int second = static_cast<int>(random.index(c.colours.size()));
    if (second != look.colour) look.colour2 = second;
  }
  look.material = kind.materials.empty() ? -1 : random.pick(kind.materials);
  const int available = static_cast<int>(kind.details.size() + c.generic_details.size());
  std::vector<int> all(available);
  for (int i = 0; i < available; ++i) all[i] = i;
  random.shuffle(all);
  look.details.assign(all.begin(), all.begin() + std::min(n_details, available));
  std::sort(look.details.begin(), look.details.end());
  return look;
}

Appearance look_alike(const Appearance& look, Random& random) {
  return look_alike_of_all({look}, random);
}

Appearance look_alike_of_all(const std::vector<Appearance>& group, Random& random) {
  const Appearance& look = group.front();
  const Catalogue& c = catalogue();
  const ObjectKind& kind = c.kinds[look.kind];
  const int available = static_cast<int>(kind.details.size() + c.generic_details.size());
  auto taken = [&](int detail) {
    return std::any_of(group.begin(), group.end(), [&](const Appearance& member) {
      return std::find(member.details.begin(), member.details.end(), detail) !=
             member.details.end();
    });
  };
  std::vector<int> others;
  for (int i = 0; i < available; ++i)
    if (!taken(i)) others.push_back(i);
  random.shuffle(others);
  Appearance twin = look;
  const std::size_t n = std::min(std::max<std::size_t>(look.details.size(), 1), others.size());
  twin.details.assign(others.begin(), others.begin() + static_cast<std::ptrdiff_t>(n));
  std::sort(twin.details.begin(), twin.details.end());
  return twin;
}

}  // namespace lost3dsg::sim
