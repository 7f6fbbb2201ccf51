// engine/similarity/colour.h: colour phrases to colours, and the colour similarity of the LSF.
// The name table (colour_names.inc, built by scripts/gen-colour-names.py) holds 1,483 names from
// CSS Color 4 (W3C), X11 rgb.txt and the XKCD colour survey (CC0); precedence for names in two
// sources: one-word names CSS > X11 > XKCD ("gray" is CSS 128), multi-word names XKCD > X11
// ("dark gray" is the survey's dark gray, darker than gray). See docs/similarity.md.
// Phrases: combinations split on "and", "or", "with", "plus", ',', '/', '&', '+', ';'
// ("red, white and blue" is three colours); in each part: a table name ("navy blue", "blue-green"),
// else modifiers before a colour (dark, light, pale, bright, deep, pastel, dull, muted, dusty,
// vivid, neon, faded, very ...), else "-ish"/"-y" words and compounds ("reddish brown" is brown
// tinted a third as much red; "blue green" the mean of the two), with filler words ignored
// ("colored", "shade of", "matte", "stripes", ...). A part that names no colour is reported, not
// guessed. All functions are pure, thread-safe and never throw for any input.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace lost3dsg {

//! sRGB (gamma-encoded) components in [0, 1], as the paper's colour table gives them.
struct Rgb {
  double r = 0;
  double g = 0;
  double b = 0;
};

//! The colour as 8-bit sRGB components, each rounded from [0, 1] (clamped) to 0..255.
std::array<std::uint8_t, 3> to_bytes(const Rgb& rgb);

//! CIELAB, D65 white point.
struct Lab {
  double l = 0;
  double a = 0;
  double b = 0;
};

//! A colour with its CIELAB coordinates precomputed (so the CIEDE2000 metric costs no pow()).
struct Colour {
  Rgb rgb;
  Lab lab;
  static Colour from_rgb(const Rgb& rgb);
};

enum class ColourSource : std::uint8_t { css, x11, xkcd };

enum class ColourMetric {
  rgb_euclidean,  //!< the paper: 1 - ||rgb1 - rgb2|| / sqrt(3)
  ciede2000,      //!< perceptual: max(0, 1 - dE00 / 100) (black vs white is 0)
};

//! The colours a phrase names.
struct ColourParse {
  std::vector<Colour> colours;       //!< one per recognised part, in order; may repeat
  std::vector<std::string> unknown;  //!< parts (canonical text) that named no colour
  bool found() const { return !colours.empty(); }
};

//! The table entry for exactly this name (canonicalised: case, '-', '_', grey/gray).
std::optional<Rgb> colour_name(std::string_view name);
//! Number of names in the table.
std::size_t colour_name_count();
//! Parses a colour phrase as described above.
ColourParse parse_colour(std::string_view phrase);
//! The colour word a person would give a measured colour: the nearest by CIEDE2000 of the basic
//! colour terms (black, white, grey, red, orange, yellow, green, blue, purple, pink, brown, beige,
//! teal, olive, navy blue), the chromatic ones also with "dark" and "light", each the colour
//! parse_colour() reads from it ("light brown" is the table's light brown).
std::string nearest_colour_name(const Rgb& rgb);

//! CIELAB of an sRGB colour.
Lab to_lab(const Rgb& rgb);
//! The CIEDE2000 colour difference (Sharma, Wu and Dalal 2005).
double ciede2000(const Lab& x, const Lab& y);
//! Similarity of two colours in [0, 1], 1 when equal.
double colour_similarity(const Colour& x, const Colour& y, ColourMetric metric);
//! Similarity of two non-empty colour sets in [0, 1], symmetric: the mean of (the mean over x of
//! its best match in y) and (the mean over y of its best match in x); for one colour each it is
//! colour_similarity(). Empty sets have no similarity (nullopt).
std::optional<double> colour_set_similarity(std::span<const Colour> x, std::span<const Colour> y,
                                            ColourMetric metric);

}  // namespace lost3dsg
