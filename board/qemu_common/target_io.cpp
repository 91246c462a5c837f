#include "board/qemu_common/target_io.hpp"

#include "board/qemu_common/semihost.hpp"

namespace phalanx::target {

void write(const char* s, std::size_t n) { board::semihost::write(s, n); }

void write(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  write(s, n);
}

void exit(int code) { board::semihost::exit(code); }

Line& Line::ch(char c) {
  if (len_ < kCap) buf_[len_++] = c;
  buf_[len_] = '\0';
  return *this;
}

Line& Line::text(const char* s) {
  while (s != nullptr && *s != '\0') ch(*s++);
  return *this;
}

Line& Line::udec(std::uint64_t v) {
  char tmp[21];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + static_cast<int>(v % 10U));
    v /= 10U;
  } while (v != 0U);
  while (n > 0) ch(tmp[--n]);
  return *this;
}

Line& Line::dec(std::int64_t v) {
  if (v < 0) {
    ch('-');
    return udec(~static_cast<std::uint64_t>(v) + 1U);  // also right for INT64_MIN
  }
  return udec(static_cast<std::uint64_t>(v));
}

Line& Line::hex(std::uint32_t v) {
  static constexpr char digits[] = "0123456789abcdef";
  text("0x");
  for (int shift = 28; shift >= 0; shift -= 4) ch(digits[(v >> shift) & 0xFU]);
  return *this;
}

Line& Line::real(double v, int decimals) {
  if (v != v) return text("nan");
  if (v < 0.0) {
    ch('-');
    v = -v;
  }
  if (v > 1e300) return text("inf");
  int exponent = 0;
  while (v >= 1e9) {
    v /= 10.0;
    ++exponent;
  }
  double scale = 1.0;
  for (int i = 0; i < decimals; ++i) scale *= 10.0;
  const auto scaled = static_cast<std::uint64_t>(v * scale + 0.5);
  const auto scale_int = static_cast<std::uint64_t>(scale);
  udec(scaled / scale_int);
  if (decimals > 0) {
    ch('.');
    std::uint64_t frac = scaled % scale_int;
    for (std::uint64_t div = scale_int / 10U; div > 0U; div /= 10U) {
      ch(static_cast<char>('0' + static_cast<int>(frac / div)));
      frac %= div;
    }
  }
  if (exponent != 0) {
    ch('e');
    dec(exponent);
  }
  return *this;
}

void Line::flush() {
  ch('\n');
  write(buf_, len_);
  len_ = 0;
  buf_[0] = '\0';
}

}  // namespace phalanx::target
