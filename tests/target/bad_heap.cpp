// The deliberately bad image of the link check's negative test: it calls
// operator new (and so malloc/free). It links only because it brings its own
// _sbrk; the link.bad_heap.detects_heap test passes only when
// check_no_heap.sh reports it.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

extern "C" void* _sbrk(std::ptrdiff_t incr) {
  alignas(8) static std::uint8_t arena[1024];
  static std::size_t used = 0;
  void* p = arena + used;
  used += static_cast<std::size_t>(incr);
  return p;
}

// Without exceptions the library's operator new would need the exception
// runtime to report failure; a plain malloc-backed one is enough to show
// that the check sees "operator new".
[[gnu::noinline, gnu::used]] void* operator new(std::size_t n) { return std::malloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

int* volatile g_escaped = nullptr;  // the allocation escapes: new cannot be elided

int main() {
  g_escaped = new int(42);
  return *g_escaped == 42 ? 0 : 1;
}
