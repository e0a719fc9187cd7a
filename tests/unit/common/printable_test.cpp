// The terminal escaping used by imp tail, log-read, ps and live.
#include "imp/common/printable.hpp"

#include <gtest/gtest.h>

namespace imp::text {
namespace {

TEST(Printable, ControlCharactersAndNewlinesEscaped) {
  EXPECT_EQ(printable("physics-1"), "physics-1");
  // A fake log line: the newline would start a new line that looks like another record.
  EXPECT_EQ(printable("ok\n12:00:00.000 ERROR learner-1@h: fake"),
            "ok\\n12:00:00.000 ERROR learner-1@h: fake");
  EXPECT_EQ(printable("a\x1b[2Jb\rc\td\x7f"), "a\\x1b[2Jb\\rc\\td\\x7f");
  EXPECT_EQ(printable(std::string("n\0ul", 4)), "n\\x00ul");
  EXPECT_EQ(printable("back\\slash"), "back\\\\slash");  // escapes stay unambiguous
}

TEST(Printable, Utf8KeptInvalidBytesAndInvisibleControlsEscaped) {
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");
  EXPECT_EQ(printable("x\xff\xc3y"), "x\\xff\\xc3y");
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");         // a surrogate is not UTF-8
  EXPECT_EQ(printable("\xc2\x9b" "2J"), "\\u009b2J");              // C1 CSI
  EXPECT_EQ(printable("a\xe2\x80\xae" "b"), "a\\u202eb");          // right-to-left override
  EXPECT_EQ(printable("a\xe2\x80\xa8" "b"), "a\\u2028b");          // line separator
}

TEST(Printable, CutAtMaxBytesOnACharacterBoundary) {
  EXPECT_EQ(printable(std::string(200, 'a'), 10), "aaaaaaaaaa...");
  EXPECT_EQ(printable("\xc3\xa9\xc3\xa9", 3), "\xc3\xa9...");
  EXPECT_EQ(printable("ab\n", 3), "ab...");  // an escape is never cut in half
}

}  // namespace
}  // namespace imp::text
