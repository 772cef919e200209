#include <gtest/gtest.h>

#include "imupose/core/error.hpp"
#include "viewer/access_policy.hpp"

namespace {

using namespace imupose::viewer;

const std::string kToken = "abcdefghijklmnop0123";

TEST(ListenAddress, ParsesV4AndV6) {
  const ListenAddress a = parse_listen_address("0.0.0.0:8080");
  EXPECT_EQ(a.host, "0.0.0.0");
  EXPECT_EQ(a.port, 8080);
  const ListenAddress b = parse_listen_address("[::1]:0");
  EXPECT_EQ(b.host, "::1");
  EXPECT_EQ(b.port, 0);
}

TEST(ListenAddress, RefusesNamesAndBadPorts) {
  EXPECT_THROW(parse_listen_address("localhost:8080"), imupose::InvalidArgument);
  EXPECT_THROW(parse_listen_address("127.0.0.1"), imupose::InvalidArgument);
  EXPECT_THROW(parse_listen_address("127.0.0.1:65536"), imupose::InvalidArgument);
  EXPECT_THROW(parse_listen_address("127.0.0.1:8o80"), imupose::InvalidArgument);
}

TEST(Loopback, OnlyLocalAddresses) {
  EXPECT_TRUE(is_loopback("127.0.0.1"));
  EXPECT_TRUE(is_loopback("127.3.2.1"));
  EXPECT_TRUE(is_loopback("::1"));
  EXPECT_FALSE(is_loopback("0.0.0.0"));
  EXPECT_FALSE(is_loopback("192.168.1.20"));
  EXPECT_FALSE(is_loopback("::"));
}

TEST(Token, LengthAndAlphabet) {
  EXPECT_EQ(token_problem(kToken), "");
  EXPECT_NE(token_problem("short"), "");
  EXPECT_NE(token_problem("abcdefghijklmnop;q"), "");
  EXPECT_NE(token_problem(std::string(257, 'a')), "");
}

TEST(AccessPolicy, WithoutTokenOnlyLoopbackHosts) {
  const AccessPolicy p("", {"127.0.0.1", 8080});
  RequestCredentials c;
  c.host = "127.0.0.1:8080";
  EXPECT_EQ(p.check(c), AccessVerdict::kAllowed);
  c.host = "localhost:8080";
  EXPECT_EQ(p.check(c), AccessVerdict::kAllowed);
  c.host = "[::1]:8080";
  EXPECT_EQ(p.check(c), AccessVerdict::kAllowed);
  c.host = "evil.example:8080";  // a rebound name
  EXPECT_EQ(p.check(c), AccessVerdict::kForeignHost);
}

TEST(AccessPolicy, TokenByQueryHeaderOrCookie) {
  const AccessPolicy p(kToken, {"0.0.0.0", 8080});
  RequestCredentials c;
  c.host = "192.168.1.20:8080";
  EXPECT_EQ(p.check(c), AccessVerdict::kNoCredentials);
  c.query_token = kToken;
  EXPECT_EQ(p.check(c), AccessVerdict::kAllowed);
  c.query_token = kToken + "x";
  EXPECT_EQ(p.check(c), AccessVerdict::kWrongToken);
  c.query_token.reset();
  c.authorization = "Bearer " + kToken;
  EXPECT_EQ(p.check(c), AccessVerdict::kAllowed);
  c.authorization = "Bearer abcdefghijklmnop0124";
  EXPECT_EQ(p.check(c), AccessVerdict::kWrongToken);
  c.authorization.clear();
  c.cookie = "other=1; poseview_token=" + kToken + "; x=2";
  EXPECT_EQ(p.check(c), AccessVerdict::kAllowed);
  c.cookie = "poseview_token_x=" + kToken;
  EXPECT_EQ(p.check(c), AccessVerdict::kNoCredentials);
  EXPECT_EQ(p.token_cookie(), "poseview_token=" + kToken + "; Path=/; HttpOnly; SameSite=Strict");
}

}  // namespace
