// Must NOT link under the guard: proves the wrap list catches a heap reference.
#include <cstdlib>

extern "C" [[noreturn]] void _start() {
  void* volatile p = std::malloc(16);
  std::free(p);
  for (;;) {
  }
}
