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

}  // namespace
}  // namespace lost3dsg::text
