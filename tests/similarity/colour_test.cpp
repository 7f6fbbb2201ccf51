// tests/similarity/colour_test.cpp: the name table, phrase parsing, and both colour metrics.
#include "engine/similarity/colour.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

namespace lost3dsg {
namespace {

using ::testing::ElementsAre;

Colour one(std::string_view phrase) {
  const ColourParse p = parse_colour(phrase);
  EXPECT_EQ(p.colours.size(), 1u) << phrase;
  return p.colours.empty() ? Colour{} : p.colours.front();
}

double similarity(std::string_view a, std::string_view b,
                  ColourMetric metric = ColourMetric::rgb_euclidean) {
  return colour_set_similarity(parse_colour(a).colours, parse_colour(b).colours, metric).value();
}

void expect_rgb(const Rgb& c, int r, int g, int b) {
  EXPECT_NEAR(c.r, r / 255.0, 1e-9);
  EXPECT_NEAR(c.g, g / 255.0, 1e-9);
  EXPECT_NEAR(c.b, b / 255.0, 1e-9);
}

TEST(ColourTableTest, HoldsCssX11AndXkcdWithCssFirstForOneWordNames) {
  EXPECT_EQ(colour_name_count(), 1483u);
  expect_rgb(*colour_name("gray"), 128, 128, 128);  // CSS, not X11's 190
  expect_rgb(*colour_name("Grey"), 128, 128, 128);
  expect_rgb(*colour_name("crimson"), 220, 20, 60);  // CSS only: X11 lacks it
  expect_rgb(*colour_name("teal"), 0, 128, 128);
  expect_rgb(*colour_name("darkgray"), 169, 169, 169);             // CSS's one-word name
  expect_rgb(*colour_name("dark gray"), 0x36, 0x37, 0x37);         // the survey's dark gray
  expect_rgb(*colour_name("Navajo-White"), 255, 222, 173);         // X11 spaced name
  expect_rgb(*colour_name("robin's egg blue"), 0x98, 0xef, 0xf9);  // XKCD only
  EXPECT_FALSE(colour_name("blorf"));
  EXPECT_FALSE(colour_name(""));
}

TEST(ColourParseTest, SimilarNamesScoreAboveDifferentOnes) {
  for (ColourMetric metric : {ColourMetric::rgb_euclidean, ColourMetric::ciede2000}) {
    EXPECT_GT(similarity("red", "crimson", metric), similarity("red", "blue", metric));
    EXPECT_GT(similarity("navy", "blue", metric), similarity("navy", "yellow", metric));
    EXPECT_DOUBLE_EQ(similarity("red", "RED", metric), 1.0);
    EXPECT_NEAR(similarity("black", "white", metric), 0.0, 1e-9);
  }
  // The paper's formula: 1 - ||rgb1 - rgb2|| / sqrt(3); red vs blue is sqrt(2) apart.
  EXPECT_NEAR(similarity("red", "blue"), 1 - std::sqrt(2.0) / std::sqrt(3.0), 1e-12);
}

TEST(ColourParseTest, ModifiersChangeLightness) {
  EXPECT_LT(one("dark green").lab.l, one("green").lab.l);
  EXPECT_LT(one("dark gray").lab.l, one("gray").lab.l);
  // Composed when the table has no such name.
  EXPECT_FALSE(colour_name("dark crimson"));
  EXPECT_LT(one("dark crimson").lab.l, one("crimson").lab.l);
  EXPECT_GT(one("light crimson").lab.l, one("crimson").lab.l);
  EXPECT_GT(one("pale crimson").lab.l, one("crimson").lab.l);
  EXPECT_LT(one("very dark crimson").lab.l, one("dark crimson").lab.l);
  // Saturation: a muted colour is closer to gray.
  const Colour muted = one("muted crimson");
  EXPECT_LT(std::hypot(muted.lab.a, muted.lab.b),
            std::hypot(one("crimson").lab.a, one("crimson").lab.b));
}

TEST(ColourParseTest, CombinationsGiveSeveralColours) {
  EXPECT_EQ(parse_colour("red and brown").colours.size(), 2u);
  EXPECT_EQ(parse_colour("black/white").colours.size(), 2u);
  EXPECT_EQ(parse_colour("red, white and blue").colours.size(), 3u);
  EXPECT_EQ(parse_colour("white with red stripes").colours.size(), 2u);
  EXPECT_EQ(parse_colour("red & blue").colours.size(), 2u);
  const ColourParse rwb = parse_colour("red, white and blue");
  expect_rgb(rwb.colours[1].rgb, 255, 255, 255);
  EXPECT_TRUE(rwb.unknown.empty());
}

TEST(ColourParseTest, HyphensIshAndCompounds) {
  expect_rgb(one("blue-green").rgb, 0x13, 0x7e, 0x6d);  // the survey's "blue green"
  expect_rgb(one("Off-White").rgb, 0xff, 0xff, 0xe4);
  // "reddish brown" is a survey name; a composed "-ish" compound leans to its last word.
  expect_rgb(one("reddish-brown").rgb, 0x7f, 0x2b, 0x0a);
  EXPECT_FALSE(colour_name("reddish crimson"));
  const Colour tinted = one("bluish crimson");
  EXPECT_GT(colour_similarity(tinted, one("crimson"), ColourMetric::rgb_euclidean),
            colour_similarity(tinted, one("blue"), ColourMetric::rgb_euclidean));
  expect_rgb(one("red-ish").rgb, 255, 0, 0);
  EXPECT_EQ(parse_colour("yellowish").colours.size(), 1u);
  EXPECT_EQ(parse_colour("greeny").colours.size(), 1u);
  // Filler words say nothing about the hue.
  expect_rgb(one("matte black colored").rgb, 0, 0, 0);
  expect_rgb(one("a shade of teal").rgb, 0, 128, 128);
}

TEST(ColourParseTest, UnknownNamesAreReportedNotGuessed) {
  const ColourParse blorf = parse_colour("blorf");
  EXPECT_FALSE(blorf.found());
  EXPECT_THAT(blorf.unknown, ElementsAre("blorf"));
  const ColourParse partly = parse_colour("red and Blorf");
  EXPECT_EQ(partly.colours.size(), 1u);
  EXPECT_THAT(partly.unknown, ElementsAre("blorf"));
  EXPECT_FALSE(parse_colour("transparent").found());
  EXPECT_FALSE(parse_colour("multicolored").found());
  EXPECT_FALSE(parse_colour("").found());
  EXPECT_TRUE(parse_colour("").unknown.empty());
  EXPECT_FALSE(parse_colour("very").found());  // a modifier without a colour
  EXPECT_FALSE(parse_colour("rouge et noir").found());
}

TEST(ColourParseTest, AnyBytesParseWithoutCrashing) {
  std::mt19937 random(11);
  for (int i = 0; i < 3000; ++i) {
    std::string s(random() % 48, '\0');
    for (char& c : s) c = static_cast<char>(random());
    const ColourParse p = parse_colour(s);
    for (const Colour& c : p.colours) {
      EXPECT_GE(c.rgb.r, 0);
      EXPECT_LE(c.rgb.r, 1);
    }
  }
  EXPECT_EQ(parse_colour(std::string(5000, '/')).colours.size(), 0u);
  EXPECT_EQ(parse_colour("very very very very dark red").colours.size(), 1u);
}

TEST(ColourSetSimilarityTest, IsSymmetricAndReducesToThePairForSingletons) {
  const auto red_brown = parse_colour("red and brown").colours;
  const auto red = parse_colour("red").colours;
  const auto blue_white = parse_colour("blue, white").colours;
  for (ColourMetric metric : {ColourMetric::rgb_euclidean, ColourMetric::ciede2000}) {
    EXPECT_DOUBLE_EQ(*colour_set_similarity(red_brown, blue_white, metric),
                     *colour_set_similarity(blue_white, red_brown, metric));
    EXPECT_DOUBLE_EQ(*colour_set_similarity(red, parse_colour("blue").colours, metric),
                     colour_similarity(red[0], parse_colour("blue").colours[0], metric));
    EXPECT_DOUBLE_EQ(*colour_set_similarity(red_brown, red_brown, metric), 1.0);
    EXPECT_GT(*colour_set_similarity(red_brown, red, metric),
              *colour_set_similarity(blue_white, red, metric));
    EXPECT_LT(*colour_set_similarity(red_brown, red, metric), 1.0);
  }
  // Mean of best matches both ways: red->red 1, brown->red s; red->{red,brown} 1.
  const double s = colour_similarity(red_brown[1], red[0], ColourMetric::rgb_euclidean);
  EXPECT_NEAR(*colour_set_similarity(red_brown, red, ColourMetric::rgb_euclidean),
              ((1 + s) / 2 + 1) / 2, 1e-12);
  EXPECT_FALSE(colour_set_similarity({}, red, ColourMetric::rgb_euclidean));
}

TEST(Ciede2000Test, MatchesSharmaWuDalalReferencePairs) {
  // Pairs 1, 7, 17 and 25 of the CIEDE2000 test data (Sharma, Wu and Dalal 2005).
  EXPECT_NEAR(ciede2000({50, 2.6772, -79.7751}, {50, 0, -82.7485}), 2.0425, 1e-4);
  EXPECT_NEAR(ciede2000({50, 0, 0}, {50, -1, 2}), 2.3669, 1e-4);
  EXPECT_NEAR(ciede2000({50, 2.5, 0}, {73, 25, -18}), 27.1492, 1e-4);
  EXPECT_NEAR(ciede2000({60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}), 1.2644, 1e-4);
  EXPECT_DOUBLE_EQ(ciede2000({40, 10, 10}, {40, 10, 10}), 0.0);
}

TEST(LabTest, ConvertsSrgbWithD65) {
  const Lab white = to_lab({1, 1, 1});
  EXPECT_NEAR(white.l, 100, 1e-3);
  EXPECT_NEAR(white.a, 0, 1e-3);
  EXPECT_NEAR(white.b, 0, 1e-3);
  const Lab red = to_lab({1, 0, 0});
  EXPECT_NEAR(red.l, 53.24, 0.01);
  EXPECT_NEAR(red.a, 80.09, 0.01);
  EXPECT_NEAR(red.b, 67.20, 0.01);
}

TEST(ColourBytesTest, RoundAndClampEachComponent) {
  EXPECT_THAT(to_bytes(*colour_name("crimson")), ElementsAre(220, 20, 60));
  EXPECT_THAT(to_bytes({0.5, -0.2, 1.7}), ElementsAre(128, 0, 255));
}

}  // namespace
}  // namespace lost3dsg
