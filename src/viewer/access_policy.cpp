#include "viewer/access_policy.hpp"

#include <arpa/inet.h>

#include <cctype>
#include <cstdint>

#include "imupose/core/error.hpp"

namespace imupose::viewer {

ListenAddress parse_listen_address(std::string_view text) {
  const auto fail = [&](const std::string& why) {
    return InvalidArgument("--listen '" + std::string(text) + "': " + why +
                           " (expected ADDR:PORT, e.g. 0.0.0.0:8080)");
  };
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos) throw fail("no port");
  std::string_view host = text.substr(0, colon);
  const std::string_view port = text.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (port.empty() || port.size() > 5) throw fail("port must be 0..65535");
  long p = 0;
  for (char c : port) {
    if (!std::isdigit(static_cast<unsigned char>(c))) throw fail("port must be 0..65535");
    p = p * 10 + (c - '0');
  }
  if (p > 65535) throw fail("port must be 0..65535");
  const std::string h(host);
  unsigned char buf[16];
  if (inet_pton(AF_INET, h.c_str(), buf) != 1 && inet_pton(AF_INET6, h.c_str(), buf) != 1)
    throw fail("'" + h + "' is not a numeric IPv4 or IPv6 address");
  return ListenAddress{h, static_cast<int>(p)};
}

bool is_loopback(std::string_view host) {
  const std::string h(host);
  unsigned char buf[16];
  if (inet_pton(AF_INET, h.c_str(), buf) == 1) return buf[0] == 127;
  return h == "::1";
}

std::string token_problem(std::string_view token) {
  if (token.size() < 16 || token.size() > 256) return "a token must have 16 to 256 characters";
  for (char c : token) {
    if (!std::isalnum(static_cast<unsigned char>(c)) &&
        std::string_view("._~+/=-").find(c) == std::string_view::npos)
      return "a token may contain only letters, digits and . _ ~ + / = -";
  }
  return {};
}

namespace {

/// The value of cookie `name` in a Cookie header ("a=1; b=2"), or empty.
std::string_view cookie_value(std::string_view header, std::string_view name) {
  std::size_t pos = 0;
  while (pos < header.size()) {
    while (pos < header.size() && (header[pos] == ' ' || header[pos] == ';')) ++pos;
    const std::size_t end = std::min(header.find(';', pos), header.size());
    const std::string_view item = header.substr(pos, end - pos);
    if (item.size() > name.size() && item.substr(0, name.size()) == name && item[name.size()] == '=')
      return item.substr(name.size() + 1);
    pos = end;
  }
  return {};
}

/// Host header without its port: "127.0.0.1:8080" -> "127.0.0.1", "[::1]:80" -> "::1".
std::string_view host_name(std::string_view host) {
  if (!host.empty() && host.front() == '[') {
    const std::size_t close = host.find(']');
    return close == std::string_view::npos ? host : host.substr(1, close - 1);
  }
  return host.substr(0, host.find(':'));
}

}  // namespace

bool AccessPolicy::matches(std::string_view candidate) const noexcept {
  // Compare every byte whatever the mismatch, so response times do not leak a prefix.
  if (candidate.size() != token_.size()) return false;
  std::uint8_t diff = 0;
  for (std::size_t i = 0; i < token_.size(); ++i) diff |= static_cast<std::uint8_t>(candidate[i] ^ token_[i]);
  return diff == 0;
}

AccessVerdict AccessPolicy::check(const RequestCredentials& c) const {
  if (!has_token()) {
    const std::string_view name = host_name(c.host);
    return name == "localhost" || is_loopback(name) ? AccessVerdict::kAllowed : AccessVerdict::kForeignHost;
  }
  std::string_view offered;
  bool any = false;
  if (c.query_token) {
    offered = *c.query_token;
    any = true;
  } else if (c.authorization.rfind("Bearer ", 0) == 0) {
    offered = std::string_view(c.authorization).substr(7);
    any = true;
  } else if (const std::string_view v = cookie_value(c.cookie, kTokenCookie); !v.empty()) {
    offered = v;
    any = true;
  }
  if (!any) return AccessVerdict::kNoCredentials;
  return matches(offered) ? AccessVerdict::kAllowed : AccessVerdict::kWrongToken;
}

std::string AccessPolicy::token_cookie() const {
  return std::string(kTokenCookie) + "=" + token_ + "; Path=/; HttpOnly; SameSite=Strict";
}

}  // namespace imupose::viewer
