// lcm.url checked as liblcm reads it, without creating an instance (--check-config).
#include "server/lcm_url.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using imupose::server::lcm_url_problem;

TEST(LcmUrl, AcceptsWhatLiblcmAccepts) {
  for (const char* url :
       {"udpm://239.255.76.67:7667?ttl=0", "udpm://", "udpm://224.0.0.1:1?ttl=255&recv_buf_size=65536",
        "memq://", "file:///tmp/x.lcmlog?mode=w", "file://rel.lcmlog", "tcpq://localhost:7700", "tcpq://",
        "mpudpm://239.1.2.3:7667"})
    EXPECT_EQ(lcm_url_problem(url), "") << url;
}

TEST(LcmUrl, NamesWhatIsWrong) {
  EXPECT_EQ(lcm_url_problem("bogus://x"),
            "unknown provider 'bogus' (expected udpm, mpudpm, memq, file or tcpq)");
  EXPECT_EQ(lcm_url_problem("239.255.76.67:7667"),
            "'239.255.76.67:7667' is not an LCM URL (expected provider://network?options)");
  EXPECT_EQ(lcm_url_problem("udpm://10.0.0.1:7667"),
            "address '10.0.0.1': expected a multicast IPv4 address 224.0.0.0 .. 239.255.255.255");
  EXPECT_EQ(lcm_url_problem("udpm://239.255.76.67:70000"), "port '70000' out of range, expected 1 .. 65535");
  EXPECT_EQ(lcm_url_problem("udpm://239.255.76.67"), "network '239.255.76.67': expected address:port");
  EXPECT_EQ(lcm_url_problem("udpm://239.255.76.67:7667?ttl=-1"), "ttl '-1' out of range, expected 0 .. 255");
  EXPECT_EQ(lcm_url_problem("udpm://239.255.76.67:7667?tll=1"),
            "option 'tll' is not known to the udpm provider");
  EXPECT_EQ(lcm_url_problem("udpm://239.255.76.67:7667?ttl"), "option 'ttl': expected name=value");
  EXPECT_EQ(lcm_url_problem("memq://x"), "memq:// takes no network, found 'x'");
  EXPECT_EQ(lcm_url_problem("file://"), "file:// needs a log file path");
  EXPECT_EQ(lcm_url_problem("file:///x?mode=rw"), "mode 'rw', expected r, w or a");
  // Echoes stay short whatever the input.
  EXPECT_LE(lcm_url_problem(std::string(500, 'z') + "://").size(), 140U);
  EXPECT_EQ(lcm_url_problem(std::string(2000, 'u')), "longer than 1024 characters, not an LCM URL");
}

}  // namespace
