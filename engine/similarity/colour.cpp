// engine/similarity/colour.cpp: the colour-name table, the phrase parser and colour metrics.
#include "engine/similarity/colour.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <numbers>

#include "engine/base/text.h"

namespace lost3dsg {

namespace {

struct NameEntry {
  std::string_view key;
  std::uint32_t rgb;  //!< 0xRRGGBB
  ColourSource source;
};

constexpr NameEntry kNames[] = {
#include "engine/similarity/colour_names.inc"
};
static_assert(std::is_sorted(std::begin(kNames), std::end(kNames),
                             [](const NameEntry& x, const NameEntry& y) { return x.key < y.key; }),
              "colour_names.inc must be sorted by key: regenerate it with the script");

Rgb to_rgb(std::uint32_t hex) {
  return {((hex >> 16) & 0xff) / 255.0, ((hex >> 8) & 0xff) / 255.0, (hex & 0xff) / 255.0};
}

std::optional<Rgb> find_key(std::string_view key) {
  const auto* it =
      std::lower_bound(std::begin(kNames), std::end(kNames), key,
                       [](const NameEntry& e, std::string_view k) { return e.key < k; });
  if (it == std::end(kNames) || it->key != key) return std::nullopt;
  return to_rgb(it->rgb);
}

// Words of a colour phrase: lower case, '-' splits too, "grey" is spelt "gray" (as the table).
std::vector<std::string> colour_words(std::string_view phrase) {
  std::string spaced = text::ascii_lower(phrase);
  std::replace(spaced.begin(), spaced.end(), '-', ' ');
  std::vector<std::string> out;
  for (std::string_view word : text::words(spaced)) {
    std::string w(word);
    for (std::size_t at = w.find("grey"); at != std::string::npos; at = w.find("grey", at)) {
      w.replace(at, 4, "gray");
    }
    out.push_back(std::move(w));
  }
  return out;
}

std::string join(std::span<const std::string> words, std::string_view separator) {
  std::string out;
  for (const std::string& w : words) {
    if (!out.empty()) out += separator;
    out += w;
  }
  return out;
}

bool is_one_of(std::string_view word, std::initializer_list<std::string_view> set) {
  return std::find(set.begin(), set.end(), word) != set.end();
}

bool is_conjunction(std::string_view w) { return is_one_of(w, {"and", "or", "with", "plus", "n"}); }

// Words that say nothing about the hue: how it is coloured, finishes, patterns, parts.
bool is_filler(std::string_view w) {
  return is_one_of(
      w, {"color",   "colour", "colored", "coloured", "colors", "colours",  "tone",     "toned",
          "tones",   "shade",  "shades",  "of",       "tint",   "tinted",   "hue",      "a",
          "an",      "the",    "mostly",  "mainly",   "mixed",  "partly",   "some",     "matte",
          "matt",    "glossy", "gloss",   "shiny",    "satin",  "polished", "metallic", "stripes",
          "striped", "stripe", "dots",    "dotted",   "spots",  "spotted",  "pattern",  "patterned",
          "accents", "accent", "trim",    "details",  "detail", "print",    "printed",  "logo",
          "handle",  "lid",    "top",     "base"});
}

// HSL, for modifiers: lightness and saturation are what "dark", "pale", "vivid" change.
struct Hsl {
  double h = 0, s = 0, l = 0;
};

Hsl to_hsl(const Rgb& c) {
  const double hi = std::max({c.r, c.g, c.b});
  const double lo = std::min({c.r, c.g, c.b});
  Hsl out;
  out.l = (hi + lo) / 2;
  const double d = hi - lo;
  if (d <= 0) return out;
  out.s = out.l > 0.5 ? d / (2 - hi - lo) : d / (hi + lo);
  if (hi == c.r) {
    out.h = (c.g - c.b) / d + (c.g < c.b ? 6 : 0);
  } else if (hi == c.g) {
    out.h = (c.b - c.r) / d + 2;
  } else {
    out.h = (c.r - c.g) / d + 4;
  }
  out.h /= 6;
  return out;
}

Rgb to_rgb(const Hsl& c) {
  if (c.s <= 0) return {c.l, c.l, c.l};
  auto channel = [](double p, double q, double t) {
    if (t < 0) t += 1;
    if (t > 1) t -= 1;
    if (t < 1.0 / 6) return p + (q - p) * 6 * t;
    if (t < 0.5) return q;
    if (t < 2.0 / 3) return p + (q - p) * (2.0 / 3 - t) * 6;
    return p;
  };
  const double q = c.l < 0.5 ? c.l * (1 + c.s) : c.l + c.s - c.l * c.s;
  const double p = 2 * c.l - q;
  return {channel(p, q, c.h + 1.0 / 3), channel(p, q, c.h), channel(p, q, c.h - 1.0 / 3)};
}

// Applies a modifier word to `c`; false when `word` is not a modifier.
bool apply_modifier(std::string_view word, Rgb& c) {
  Hsl x = to_hsl(c);
  auto lighten = [&](double f) { x.l += (1 - x.l) * f; };
  auto saturate = [&](double f) { x.s = std::min(1.0, x.s * f); };
  if (is_one_of(word, {"dark", "darker"})) {
    x.l *= 0.6;
  } else if (is_one_of(word, {"darkish", "dim"})) {
    x.l *= 0.8;
  } else if (is_one_of(word, {"deep", "rich"})) {
    x.l *= 0.7;
    saturate(1.2);
  } else if (is_one_of(word, {"light", "lighter"})) {
    lighten(0.45);
  } else if (word == "lightish") {
    lighten(0.25);
  } else if (word == "pale") {
    lighten(0.55);
    saturate(0.7);
  } else if (is_one_of(word, {"pastel", "soft"})) {
    lighten(0.5);
    saturate(0.75);
  } else if (word == "bright") {
    saturate(1.25);
    if (x.l < 0.5) x.l += (0.5 - x.l) * 0.4;
  } else if (is_one_of(word, {"vivid", "vibrant", "intense", "saturated", "neon", "fluorescent"})) {
    saturate(1.35);
  } else if (is_one_of(word, {"dull", "muted", "dusty", "desaturated", "washed", "dirty"})) {
    saturate(0.6);
  } else if (word == "faded") {
    saturate(0.6);
    lighten(0.25);
  } else if (!is_one_of(word, {"medium", "mid"})) {
    return false;
  }
  c = to_rgb(x);
  return true;
}

// The colour a word names on its own, with how strongly it counts in a compound: 1 for a colour
// word, 1/3 for an "-ish"/"-y" word ("reddish brown": mostly brown).
struct WordColour {
  Rgb rgb;
  double weight = 1;
};

std::optional<WordColour> word_colour(const std::string& word) {
  if (auto c = find_key(word)) return WordColour{*c, 1};
  std::string_view stem(word);
  if (stem.size() > 4 && stem.ends_with("ish")) {
    stem.remove_suffix(3);
  } else if (stem.size() > 3 && stem.ends_with("y")) {
    stem.remove_suffix(1);
  } else {
    return std::nullopt;
  }
  const std::string candidates[] = {
      std::string(stem),                                       // yellowish, greeny
      std::string(stem) + "e",                                 // bluish, purplish
      stem.size() > 2 && stem.back() == stem[stem.size() - 2]  // reddish
          ? std::string(stem.substr(0, stem.size() - 1))
          : std::string(),
  };
  for (const std::string& candidate : candidates) {
    if (candidate.empty()) continue;
    if (auto c = find_key(candidate)) return WordColour{*c, 1.0 / 3};
  }
  return std::nullopt;
}

std::optional<Rgb> parse_part(std::span<const std::string> words);

// "dark navy blue", "very pale pink": modifiers (and "very") before a colour.
std::optional<Rgb> parse_modified(std::span<const std::string> words) {
  std::size_t times = 1;
  std::size_t first = 0;
  while (first < words.size() && is_one_of(words[first], {"very", "really", "extra"})) {
    ++times;
    ++first;
  }
  if (words.size() - first < 2) return std::nullopt;
  Rgb probe{0.5, 0.4, 0.3};
  if (!apply_modifier(words[first], probe)) return std::nullopt;
  std::optional<Rgb> base = parse_part(words.subspan(first + 1));
  if (!base) return std::nullopt;
  for (std::size_t i = 0; i < times; ++i) apply_modifier(words[first], *base);
  return base;
}

// "blue green", "reddish brown", "greenish": every word a colour; the weighted mean.
std::optional<Rgb> parse_compound(std::span<const std::string> words) {
  Rgb sum;
  double total = 0;
  for (std::size_t i = 0; i < words.size(); ++i) {
    std::optional<WordColour> c = word_colour(words[i]);
    if (!c) return std::nullopt;
    const double weight = (i + 1 == words.size()) ? 1.0 : c->weight;  // the last word is the head
    sum.r += weight * c->rgb.r;
    sum.g += weight * c->rgb.g;
    sum.b += weight * c->rgb.b;
    total += weight;
  }
  return Rgb{sum.r / total, sum.g / total, sum.b / total};
}

std::optional<Rgb> parse_part(std::span<const std::string> words) {
  if (words.empty()) return std::nullopt;
  if (auto c = find_key(join(words, " "))) return c;
  if (words.size() > 1) {
    if (auto c = find_key(join(words, ""))) return c;  // "navajo white" as CSS "navajowhite"
  }
  if (auto c = parse_modified(words)) return c;
  return parse_compound(words);
}

double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double lab_f(double t) {
  constexpr double delta = 6.0 / 29;
  return t > delta * delta * delta ? std::cbrt(t) : t / (3 * delta * delta) + 4.0 / 29;
}

}  // namespace

Colour Colour::from_rgb(const Rgb& rgb) { return {rgb, to_lab(rgb)}; }

std::optional<Rgb> colour_name(std::string_view name) {
  return find_key(join(colour_words(name), " "));
}

std::size_t colour_name_count() { return std::size(kNames); }

ColourParse parse_colour(std::string_view phrase) {
  ColourParse out;
  // Parts: split on punctuation separators first, then on conjunction words.
  std::string separated(phrase);
  for (char& c : separated) {
    if (c == ',' || c == '/' || c == '&' || c == '+' || c == ';' || c == '|') c = '\n';
  }
  std::size_t start = 0;
  while (start <= separated.size()) {
    const std::size_t end = std::min(separated.find('\n', start), separated.size());
    const std::vector<std::string> words =
        colour_words(std::string_view(separated).substr(start, end - start));
    start = end + 1;
    std::vector<std::string> part;
    auto finish_part = [&] {
      if (part.empty()) return;
      if (auto c = parse_part(part)) {
        out.colours.push_back(Colour::from_rgb(*c));
      } else {
        out.unknown.push_back(join(part, " "));
      }
      part.clear();
    };
    for (const std::string& w : words) {
      if (is_conjunction(w)) {
        finish_part();
      } else if (w == "ish" && !part.empty()) {
        part.back() += "ish";  // "red-ish"
      } else if (!is_filler(w)) {
        part.push_back(w);
      }
    }
    finish_part();
  }
  return out;
}

std::string nearest_colour_name(const Rgb& rgb) {
  static const std::vector<std::pair<std::string, Lab>> palette = [] {
    std::vector<std::pair<std::string, Lab>> names;
    const auto add = [&](const std::string& name) {
      names.emplace_back(name, parse_colour(name).colours.at(0).lab);
    };
    for (const char* plain : {"black", "white", "grey", "beige", "navy blue"}) add(plain);
    for (const char* hue :
         {"red", "orange", "yellow", "green", "blue", "purple", "pink", "brown", "teal", "olive"}) {
      for (const char* modifier : {"", "dark ", "light "}) add(std::string(modifier) + hue);
    }
    for (const char* shade : {"dark grey", "light grey"}) add(shade);
    return names;
  }();
  const Lab lab = to_lab(rgb);
  const auto nearest =
      std::min_element(palette.begin(), palette.end(), [&](const auto& x, const auto& y) {
        return ciede2000(lab, x.second) < ciede2000(lab, y.second);
      });
  return nearest->first;
}

Lab to_lab(const Rgb& rgb) {
  const double r = srgb_to_linear(rgb.r), g = srgb_to_linear(rgb.g), b = srgb_to_linear(rgb.b);
  const double x = 0.4124564 * r + 0.3575761 * g + 0.1804375 * b;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = 0.0193339 * r + 0.1191920 * g + 0.9503041 * b;
  const double fx = lab_f(x / 0.95047), fy = lab_f(y), fz = lab_f(z / 1.08883);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

double ciede2000(const Lab& x, const Lab& y) {
  constexpr double pi = std::numbers::pi;
  constexpr double deg = pi / 180;
  constexpr double pow25_7 = 6103515625.0;  // 25^7
  const double c1 = std::hypot(x.a, x.b), c2 = std::hypot(y.a, y.b);
  const double c_mean7 = std::pow((c1 + c2) / 2, 7);
  const double g = 0.5 * (1 - std::sqrt(c_mean7 / (c_mean7 + pow25_7)));
  const double a1 = (1 + g) * x.a, a2 = (1 + g) * y.a;
  const double c1p = std::hypot(a1, x.b), c2p = std::hypot(a2, y.b);
  auto hue = [&](double b, double a) {
    if (a == 0 && b == 0) return 0.0;
    const double h = std::atan2(b, a);
    return h < 0 ? h + 2 * pi : h;
  };
  const double h1 = hue(x.b, a1), h2 = hue(y.b, a2);
  const double dl = y.l - x.l;
  const double dc = c2p - c1p;
  const bool achromatic = c1p * c2p == 0;
  double dh = 0;
  if (!achromatic) {
    dh = h2 - h1;
    if (dh > pi) dh -= 2 * pi;
    if (dh < -pi) dh += 2 * pi;
  }
  const double d_big_h = 2 * std::sqrt(c1p * c2p) * std::sin(dh / 2);
  const double l_mean = (x.l + y.l) / 2;
  const double c_mean = (c1p + c2p) / 2;
  double h_mean = h1 + h2;
  if (!achromatic) {
    if (std::abs(h1 - h2) <= pi) {
      h_mean = (h1 + h2) / 2;
    } else if (h1 + h2 < 2 * pi) {
      h_mean = (h1 + h2 + 2 * pi) / 2;
    } else {
      h_mean = (h1 + h2 - 2 * pi) / 2;
    }
  }
  const double t = 1 - 0.17 * std::cos(h_mean - 30 * deg) + 0.24 * std::cos(2 * h_mean) +
                   0.32 * std::cos(3 * h_mean + 6 * deg) - 0.20 * std::cos(4 * h_mean - 63 * deg);
  const double d_theta = 30 * deg * std::exp(-std::pow((h_mean / deg - 275) / 25, 2));
  const double c_mean_p7 = std::pow(c_mean, 7);
  const double rc = 2 * std::sqrt(c_mean_p7 / (c_mean_p7 + pow25_7));
  const double l50 = (l_mean - 50) * (l_mean - 50);
  const double sl = 1 + 0.015 * l50 / std::sqrt(20 + l50);
  const double sc = 1 + 0.045 * c_mean;
  const double sh = 1 + 0.015 * c_mean * t;
  const double rt = -std::sin(2 * d_theta) * rc;
  const double tl = dl / sl, tc = dc / sc, th = d_big_h / sh;
  return std::sqrt(std::max(0.0, tl * tl + tc * tc + th * th + rt * tc * th));
}

double colour_similarity(const Colour& x, const Colour& y, ColourMetric metric) {
  if (metric == ColourMetric::ciede2000) return std::max(0.0, 1 - ciede2000(x.lab, y.lab) / 100);
  const double dr = x.rgb.r - y.rgb.r, dg = x.rgb.g - y.rgb.g, db = x.rgb.b - y.rgb.b;
  return std::clamp(1 - std::sqrt(dr * dr + dg * dg + db * db) / std::numbers::sqrt3, 0.0, 1.0);
}

std::optional<double> colour_set_similarity(std::span<const Colour> x, std::span<const Colour> y,
                                            ColourMetric metric) {
  if (x.empty() || y.empty()) return std::nullopt;
  if (x.size() == 1 && y.size() == 1) return colour_similarity(x[0], y[0], metric);
  auto best_matches = [&](std::span<const Colour> from, std::span<const Colour> to) {
    double sum = 0;
    for (const Colour& c : from) {
      double best = 0;
      for (const Colour& d : to) best = std::max(best, colour_similarity(c, d, metric));
      sum += best;
    }
    return sum / static_cast<double>(from.size());
  };
  return (best_matches(x, y) + best_matches(y, x)) / 2;
}

std::array<std::uint8_t, 3> to_bytes(const Rgb& rgb) {
  auto byte = [](double c) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255));
  };
  return {byte(rgb.r), byte(rgb.g), byte(rgb.b)};
}

}  // namespace lost3dsg
