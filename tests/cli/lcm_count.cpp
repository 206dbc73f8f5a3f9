// Counts the LCM messages that reach a subscriber: `lcm_count URL N TIMEOUT_S [CHANNEL]`
// subscribes to every channel on URL, prints "ready" once it listens, then returns when N
// messages have come (with CHANNEL: N on that channel, the sender's last) or TIMEOUT_S has
// passed, printing how many came in all. For the telemetry test, which runs it with
// lcm-logplayer inside a private network namespace. LCM's C API: the C++ wrapper's untyped
// subscription trips UBSan's vptr check inside LCM 1.3's own header.
#include <lcm/lcm.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

struct Counts {
  const char* until = nullptr;  // null: count every channel towards N
  long all = 0;
  long towards = 0;
};

extern "C" void count_message(const lcm_recv_buf_t*, const char* channel, void* user) {
  Counts& c = *static_cast<Counts*>(user);
  ++c.all;
  if (c.until == nullptr || std::strcmp(channel, c.until) == 0) ++c.towards;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: lcm_count URL N TIMEOUT_S [CHANNEL]\n");
    return 2;
  }
  lcm_t* lcm = lcm_create(argv[1]);
  if (lcm == nullptr) {
    std::fprintf(stderr, "lcm_count: cannot open %s\n", argv[1]);
    return 1;
  }
  const long wanted = std::strtol(argv[2], nullptr, 10);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(std::strtol(argv[3], nullptr, 10));
  Counts count;
  if (argc == 5) count.until = argv[4];
  lcm_subscribe(lcm, ".*", count_message, &count);
  std::printf("ready\n");
  std::fflush(stdout);
  while (count.towards < wanted && std::chrono::steady_clock::now() < deadline) lcm_handle_timeout(lcm, 100);
  std::printf("%ld\n", count.all);
  lcm_destroy(lcm);
  return 0;
}
