#include "latentslam/util/utf8.h"

#include <gtest/gtest.h>

namespace lslam {
namespace {

TEST(Utf8Test, AcceptsWellFormedTextOnly) {
  for (const char* ok : {"", "yaw", "gier\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x9a\x81", "\xf4\x8f\xbf\xbf"}) {
    EXPECT_TRUE(IsValidUtf8(ok)) << ok;
  }
  for (const char* bad : {"\xff", "a\x80", "\xc3", "\xe2\x82", "\xc0\xaf",  // stray, truncated, overlong '/'
                          "\xe0\x80\xaf", "\xed\xa0\x80",                   // overlong, a UTF-16 surrogate
                          "\xf4\x90\x80\x80", "\xf8\x88\x80\x80\x80"}) {    // above U+10FFFF, 5 bytes
    EXPECT_FALSE(IsValidUtf8(bad)) << bad;
  }
}

}  // namespace
}  // namespace lslam
