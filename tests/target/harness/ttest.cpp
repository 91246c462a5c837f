// The ttest runner: the table, the failure record and main().
#include "tests/target/harness/ttest.hpp"

namespace phalanx::ttest {
namespace {
struct Entry {
  const char* name;
  TestFn fn;
};
Entry g_tests[kMaxTests];
int g_count = 0;
bool g_overflow = false;

bool g_failed = false;
target::Line g_message;
}  // namespace

Registrar::Registrar(const char* name, TestFn fn) {
  if (g_count >= kMaxTests) {
    g_overflow = true;
    return;
  }
  g_tests[g_count++] = Entry{name, fn};
}

target::Line& failure(const char* file, int line) {
  g_failed = true;
  g_message.text(file).ch(':').dec(line).text(": ");
  return g_message;
}

}  // namespace phalanx::ttest

int main() {
  using namespace phalanx;
  int passed = 0;
  int failed = 0;
  target::Line line;
  if (ttest::g_count == 0) {
    line.text("FAIL no tests registered (did the static constructors run?)").flush();
    failed = 1;
  }
  if (ttest::g_overflow) {
    line.text("FAIL more than ").dec(ttest::kMaxTests).text(" tests: raise ttest::kMaxTests").flush();
    ++failed;
  }
  for (int i = 0; i < ttest::g_count; ++i) {
    ttest::g_failed = false;
    ttest::g_tests[i].fn();
    if (ttest::g_failed) {
      ++failed;
      line.text("FAIL ").text(ttest::g_tests[i].name).text(": ").text(ttest::g_message.c_str()).flush();
      ttest::g_message = target::Line{};
    } else {
      ++passed;
      line.text("PASS ").text(ttest::g_tests[i].name).flush();
    }
  }
  line.dec(passed).text(" passed, ").dec(failed).text(" failed").flush();
  return failed > target::kMaxFailureExit ? target::kMaxFailureExit : failed;
}
