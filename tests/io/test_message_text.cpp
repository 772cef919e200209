#include "io/message_text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace imupose::io {
namespace {

TEST(MessageText, ExcerptKeepsShortPrintableTextAndCutsLongText) {
  EXPECT_EQ(excerpt("walk"), "walk");
  EXPECT_EQ(excerpt("caf\xc3\xa9"), "caf\xc3\xa9");  // valid UTF-8 stays
  EXPECT_EQ(excerpt(std::string(100, 'a')), std::string(80, 'a') + "... (100 bytes)");
  EXPECT_EQ(excerpt("abcdef", 3), "abc... (6 bytes)");
}

TEST(MessageText, ExcerptEscapesControlAndInvalidBytes) {
  EXPECT_EQ(excerpt(std::string("a\0b\n\xff", 5)), "a\\x00b\\x0a\\xff");
  EXPECT_EQ(excerpt("\xc3"), "\\xc3");  // a truncated UTF-8 sequence is not valid
  std::string binary;
  for (int i = 0; i < 300; ++i) binary += static_cast<char>((i * 131 + 7) % 256);
  EXPECT_EQ(excerpt(binary), "(binary data, 300 bytes)");
}

TEST(MessageText, PrintableMessageStaysShortForBinaryFullOfQuotes) {
  std::string binary;
  for (int i = 0; i < 100000; ++i) binary += static_cast<char>(i % 5 == 0 ? '\'' : (i * 131 + 7) % 256);
  const std::string out = printable_message("f.bvh:1: found '" + binary + "'");
  EXPECT_LT(out.size(), 3000u);
  EXPECT_EQ(out.rfind("f.bvh:1: found '", 0), 0u);
}

TEST(MessageText, PrintableMessageShortensQuotedEchoesOnly) {
  const std::string long_cell(500, '7');
  EXPECT_EQ(printable_message("f.csv:2: found '" + long_cell + "'\n  next"),
            "f.csv:2: found '" + std::string(80, '7') + "... (500 bytes)'\n  next");
  EXPECT_EQ(printable_message("no quotes \x01 here"), "no quotes \\x01 here");
  const std::string tail(5000, 'z');
  const std::string out = printable_message("unquoted " + tail);
  EXPECT_LT(out.size(), 1400u);
  EXPECT_NE(out.find("(5009 bytes)"), std::string::npos);
}

}  // namespace
}  // namespace imupose::io
