// One event, one line: foreign text inside a quoted log field.
#include "server/log_text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using imupose::server::one_line;

TEST(LogText, LineBreaksQuotesAndControlBytes) {
  EXPECT_EQ(one_line("cfg.yaml: 2 problem(s):\n  - a: x\n  - b: y\n"),
            "cfg.yaml: 2 problem(s): |   - a: x |   - b: y");
  EXPECT_EQ(one_line("say \"hi\"\r\n\tnow"), "say 'hi' |  now");
  EXPECT_EQ(one_line("plain"), "plain");
  const std::string longer = one_line(std::string(5000, 'x'));
  EXPECT_EQ(longer, std::string(1000, 'x') + "...");
}

}  // namespace
