#pragma once
// The dashboard's gate, pure (no server, no socket): which Host and Origin
// headers a request may carry, whether it presented the per-run token, and
// the token itself. `phalanx ui` moves a robot from a browser, so:
//   - Host must name this server (127.0.0.1 / localhost / [::1] or the
//     --listen address, with our port): a DNS-rebinding page reaches us
//     under its own name and is refused (403);
//   - Origin, when present, must be this server's own origin
//     (http://HOST:PORT of an allowed host): a foreign page's fetch or
//     WebSocket is refused (403). A client without Origin (curl, a script)
//     is not a browser page; it still needs the token to write;
//   - writes (commands, parameters) need the token, 128 random bits in hex,
//     compared in constant time. Without it the page is a read-only viewer.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace phalanx::ui {

/// 32 hex digits from the system's random source (std::random_device).
[[nodiscard]] std::string make_token();

/// Equality that takes the same time wherever the first difference is.
[[nodiscard]] bool token_equal(std::string_view a, std::string_view b);

class RequestGate {
 public:
  /// `listen`: the address the server binds ("127.0.0.1", "0.0.0.0", "192.168.1.5");
  /// `port`: the bound port; `token`: the run's token.
  RequestGate(const std::string& listen, std::uint16_t port, std::string token);

  /// "" when the Host header names this server, else why not.
  [[nodiscard]] std::string check_host(std::string_view host) const;
  /// "" when there is no Origin or it is this server's own, else why not.
  [[nodiscard]] std::string check_origin(std::string_view origin) const;
  /// Whether `presented` is the token.
  [[nodiscard]] bool authorised(std::string_view presented) const { return token_equal(presented, token_); }

  [[nodiscard]] const std::string& token() const { return token_; }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] const std::vector<std::string>& hosts() const { return hosts_; }

 private:
  std::vector<std::string> hosts_;  // host names accepted, without the port
  std::uint16_t port_;
  std::string token_;
};

/// The value of `key` in a query string ("a=1&token=xyz"), "" if absent.
[[nodiscard]] std::string query_value(std::string_view query, std::string_view key);

}  // namespace phalanx::ui
