// The dashboard's gate (see ui_security.hpp).
#include "host_tools/ui/ui_security.hpp"

#include <algorithm>
#include <cctype>
#include <random>

namespace phalanx::ui {

namespace {

constexpr std::size_t kTokenWords = 4;  // 4 x 32 bits
constexpr std::string_view kHex = "0123456789abcdef";
constexpr unsigned kNibble = 0xFU;
constexpr unsigned kNibbleBits = 4U;
constexpr unsigned kWordBits = 32U;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

std::string make_token() {
  std::random_device rd;
  std::string out;
  for (std::size_t w = 0; w < kTokenWords; ++w) {
    const std::uint32_t v = rd();
    for (unsigned b = kWordBits; b > 0; b -= kNibbleBits) out.push_back(kHex[(v >> (b - kNibbleBits)) & kNibble]);
  }
  return out;
}

bool token_equal(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0U : 1U;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto ca = static_cast<unsigned char>(i < a.size() ? a[i] : 0);
    const auto cb = static_cast<unsigned char>(i < b.size() ? b[i] : 0);
    diff |= static_cast<unsigned>(ca ^ cb);
  }
  return diff == 0U && !b.empty();
}

RequestGate::RequestGate(const std::string& listen, std::uint16_t port, std::string token)
    : port_(port), token_(std::move(token)) {
  hosts_ = {"127.0.0.1", "localhost", "[::1]"};
  // An explicit address (--listen) is reachable under that address too; the
  // wildcard is not a name a browser puts in Host.
  if (!listen.empty() && listen != "0.0.0.0" && listen != "::" &&
      std::find(hosts_.begin(), hosts_.end(), listen) == hosts_.end()) {
    hosts_.push_back(listen.find(':') != std::string::npos ? "[" + listen + "]" : listen);
  }
}

std::string RequestGate::check_host(std::string_view host) const {
  if (host.empty()) return "no Host header";
  const std::string h = lower(host);
  for (const std::string& name : hosts_) {
    if (h == name + ":" + std::to_string(port_)) return "";
  }
  return "Host '" + std::string(host) + "' is not this server (DNS rebinding?)";
}

std::string RequestGate::check_origin(std::string_view origin) const {
  if (origin.empty()) return "";
  const std::string o = lower(origin);
  for (const std::string& name : hosts_) {
    if (o == "http://" + name + ":" + std::to_string(port_)) return "";
  }
  return "Origin '" + std::string(origin) + "' is not this server's page";
}

std::string query_value(std::string_view query, std::string_view key) {
  std::size_t pos = 0;
  while (pos <= query.size()) {
    const std::size_t amp = std::min(query.find('&', pos), query.size());
    const std::string_view item = query.substr(pos, amp - pos);
    const std::size_t eq = item.find('=');
    if (eq != std::string_view::npos && item.substr(0, eq) == key) return std::string(item.substr(eq + 1));
    pos = amp + 1;
  }
  return "";
}

}  // namespace phalanx::ui
