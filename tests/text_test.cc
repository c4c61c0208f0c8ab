#include "latentslam/util/text.h"

#include <gtest/gtest.h>

namespace lslam {
namespace {

TEST(TextTest, SplitCsvFieldsTrimsAndUnquotesEachField) {
  EXPECT_EQ(SplitCsvFields(" a, b ,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(SplitCsvFields("\"x y\" ,  \r"), (std::vector<std::string>{"x y", ""}));
  EXPECT_EQ(SplitCsvFields("\"a,b\""), (std::vector<std::string>{"\"a", "b\""})) << "no quoting rules";
}

TEST(TextTest, NumbersAndSizes) {
  EXPECT_EQ(NumberText(0.1), "0.1");
  EXPECT_EQ(NumberText(1e-7), "1e-07");
  EXPECT_EQ(SizeText(640, 480), "640x480");
}

}  // namespace
}  // namespace lslam
