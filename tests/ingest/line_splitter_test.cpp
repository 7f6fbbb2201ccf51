#include "ingest/line_splitter.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace lost3dsg {
namespace {

using Lines = std::vector<std::pair<std::string, std::size_t>>;

Lines split(const std::vector<std::string>& chunks, std::size_t max_line_bytes) {
  LineSplitter splitter(max_line_bytes);
  Lines lines;
  const LineSplitter::OnLine on_line = [&](std::string_view text, std::size_t length) {
    lines.emplace_back(std::string(text), length);
  };
  for (const std::string& chunk : chunks) splitter.feed(chunk, on_line);
  splitter.finish(on_line);
  return lines;
}

TEST(LineSplitter, LinesCutAcrossReadsComeOutWhole) {
  EXPECT_EQ(split({"ab", "c\nd", "e\n\nf"}, 100),
            (Lines{{"abc", 3}, {"de", 2}, {"", 0}, {"f", 1}}));
}

TEST(LineSplitter, ConsumedCountsTheBytesOfWholeLinesOnly) {
  LineSplitter splitter(100);
  splitter.feed("one\ntw", [](std::string_view, std::size_t) {});
  EXPECT_EQ(splitter.consumed(), 4u) << "where the next line starts, for a resume";
}

TEST(LineSplitter, ALineOverTheLimitKeepsOnlyItsStartButItsFullLength) {
  const std::string huge(3 * LineSplitter::kKeptOfLongLine, 'x');
  const Lines lines = split({huge.substr(0, 5000), huge.substr(5000), "\nok\n"}, 6000);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].first.size(), LineSplitter::kKeptOfLongLine);
  EXPECT_EQ(lines[0].second, huge.size());
  EXPECT_EQ(lines[1], (std::pair<std::string, std::size_t>{"ok", 2}));
}

}  // namespace
}  // namespace lost3dsg
