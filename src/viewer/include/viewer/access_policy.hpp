// Who may use the viewer. LCM has no authentication, so whoever reaches the page sees the wearer's
// body: on a loopback address (the default, 127.0.0.1:8080) only this machine's users can, and the
// Host header must name a loopback host (a page elsewhere cannot rebind a name of its own to
// 127.0.0.1 and read the poses); any other address needs a token, given as `?token=`, as
// `Authorization: Bearer`, or as the cookie the page request with a valid token sets.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace imupose::viewer {

struct ListenAddress {
  std::string host;  ///< IPv4 dotted quad, or an IPv6 address without brackets
  int port = 8080;
};

/// "ADDR:PORT" or "[V6ADDR]:PORT" (port 0..65535; 0: any free port). Throws InvalidArgument.
ListenAddress parse_listen_address(std::string_view text);
/// 127.0.0.0/8 or ::1.
bool is_loopback(std::string_view host);
/// Tokens are 16..256 characters of [A-Za-z0-9._~+/=-], so that they survive URLs and cookies
/// unescaped and are not guessable by being short. Empty when valid, else the reason.
std::string token_problem(std::string_view token);

constexpr std::string_view kTokenCookie = "poseview_token";

struct RequestCredentials {
  std::optional<std::string> query_token;
  std::string authorization;  ///< the Authorization header, "" when absent
  std::string cookie;         ///< the Cookie header, "" when absent
  std::string host;           ///< the Host header
};

enum class AccessVerdict { kAllowed, kNoCredentials, kWrongToken, kForeignHost };

class AccessPolicy {
 public:
  /// `token` empty: no token (then `address` must be loopback; the caller checks at start-up).
  AccessPolicy(std::string token, ListenAddress address)
      : token_(std::move(token)), address_(std::move(address)) {}

  [[nodiscard]] AccessVerdict check(const RequestCredentials& c) const;
  [[nodiscard]] bool has_token() const noexcept { return !token_.empty(); }
  /// The Set-Cookie value that lets the page's later requests carry the token.
  [[nodiscard]] std::string token_cookie() const;

 private:
  [[nodiscard]] bool matches(std::string_view candidate) const noexcept;
  std::string token_;
  ListenAddress address_;
};

}  // namespace imupose::viewer
