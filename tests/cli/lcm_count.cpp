// Counts the LCM messages that reach a subscriber: `lcm_count URL N TIMEOUT_S` subscribes to
// every channel on URL, prints "ready" once it listens, then returns when N messages have come
// or TIMEOUT_S has passed, printing how many came. For the telemetry test, which runs it with
// lcm-logplayer inside a private network namespace. LCM's C API: the C++ wrapper's untyped
// subscription trips UBSan's vptr check inside LCM 1.3's own header.
#include <lcm/lcm.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace {

extern "C" void count_message(const lcm_recv_buf_t*, const char*, void* count) { ++*static_cast<long*>(count); }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: lcm_count URL N TIMEOUT_S\n");
    return 2;
  }
  lcm_t* lcm = lcm_create(argv[1]);
  if (lcm == nullptr) {
    std::fprintf(stderr, "lcm_count: cannot open %s\n", argv[1]);
    return 1;
  }
  const long wanted = std::strtol(argv[2], nullptr, 10);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(std::strtol(argv[3], nullptr, 10));
  long count = 0;
  lcm_subscribe(lcm, ".*", count_message, &count);
  std::printf("ready\n");
  std::fflush(stdout);
  while (count < wanted && std::chrono::steady_clock::now() < deadline) lcm_handle_timeout(lcm, 100);
  std::printf("%ld\n", count);
  lcm_destroy(lcm);
  return 0;
}
