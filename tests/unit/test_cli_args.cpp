// The command-line helpers every program shares (common/cli).
#include <gtest/gtest.h>

#include "papertrack/cli/args.hpp"

namespace papertrack::cli {
namespace {

TEST(SplitList, TakesCommaSeparatedItemsAndDropsEmptyOnes) {
  EXPECT_EQ(split_list("physics,isometric,oracle"),
            (std::vector<std::string>{"physics", "isometric", "oracle"}));
  EXPECT_EQ(split_list("a,,b,"), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(split_list("").empty());
  EXPECT_EQ(split_list("one"), (std::vector<std::string>{"one"}));
}

}  // namespace
}  // namespace papertrack::cli
