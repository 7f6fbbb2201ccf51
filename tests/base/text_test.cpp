// engine/base/text.h: printable() shows the control characters a terminal would obey, and leaves
// every other byte as it is.
#include "engine/base/text.h"

#include <gtest/gtest.h>

namespace lost3dsg::text {
namespace {

TEST(Printable, ControlCharactersBecomeVisibleAndTheRestStays) {
  // An escape sequence that would clear the screen, a bell, a carriage return, DEL.
  EXPECT_EQ(printable("mug\x1b[2J\a\r\x7f"), "mug\\x1b[2J\\x07\\x0d\\x7f");
  // C1 controls as UTF-8 writes them (U+009B is a one-byte CSI for some terminals).
  EXPECT_EQ(printable("a\xC2\x9B"
                      "b"),
            "a\\u009bb");
  // Other UTF-8, U+00A0 and up included, is text.
  EXPECT_EQ(printable("caf\xC3\xA9 \xC2\xA0 \xE2\x82\xAC"), "caf\xC3\xA9 \xC2\xA0 \xE2\x82\xAC");
  EXPECT_EQ(printable("two\nlines\ttab"), "two\\x0alines\\x09tab");
  EXPECT_EQ(printable("two\nlines", /*keep_newlines=*/true), "two\nlines");
  EXPECT_EQ(printable("ends with \xC2"), "ends with \xC2") << "a lone lead byte is no C1";
  EXPECT_EQ(printable(printable("\x1b")), printable("\x1b")) << "printing twice changes nothing";
}

TEST(Utf8Length, CountsWellFormedSequencesAndRefusesTheRest) {
  EXPECT_EQ(utf8_length("a", 0), 1u);
  EXPECT_EQ(utf8_length("\xC3\xA9", 0), 2u);          // e acute
  EXPECT_EQ(utf8_length("\xE2\x82\xAC", 0), 3u);      // euro sign
  EXPECT_EQ(utf8_length("\xF0\x9F\x98\x80", 0), 4u);  // an emoji
  EXPECT_EQ(utf8_length("\xA9", 0), 0u) << "a continuation byte starts nothing";
  EXPECT_EQ(utf8_length("\xC0\xAF", 0), 0u) << "overlong";
  EXPECT_EQ(utf8_length("\xED\xA0\x80", 0), 0u) << "a surrogate";
  EXPECT_EQ(utf8_length("\xF4\x90\x80\x80", 0), 0u) << "above U+10FFFF";
  EXPECT_EQ(utf8_length("ab\xE2\x82", 2), 0u) << "cut short by the end";
}

}  // namespace
}  // namespace lost3dsg::text
