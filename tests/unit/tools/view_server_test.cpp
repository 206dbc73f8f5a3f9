// `boogie view`'s web server from several clients at once (also under TSan: the debug-tsan
// preset): every answer whole and right, and stop() ends its threads.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <httplib.h>

#include "view_server.hpp"

namespace boogie::cli {
namespace {

TEST(ViewServer, AnswersSeveralClientsAtOnceAndStops) {
  const auto page = std::filesystem::temp_directory_path() / ("boogie-view-server-" + std::to_string(::getpid()));
  std::filesystem::create_directories(page);
  const std::string html = "<!doctype html><title>boogie</title><script type=module src=viewer.js></script>";
  const std::string js = "export const frames = 42;\n";
  std::ofstream(page / "index.html") << html;
  std::ofstream(page / "viewer.js") << js;
  const std::string replay(200'000, 'x');  // larger than a socket buffer: sent in pieces

  ViewServer server(page, "\"" + replay + "\"", 0);
  ASSERT_GT(server.port(), 0);
  constexpr int kClients = 4;
  constexpr int kRequests = 15;
  std::atomic<int> right{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&] {
      httplib::Client client("127.0.0.1", server.port());
      for (int i = 0; i < kRequests; ++i) {
        const auto a = client.Get("/replay.json");
        const auto b = client.Get("/");
        const auto m = client.Get("/viewer.js");
        if (a && a->status == 200 && a->body.size() == replay.size() + 2 && a->get_header_value("Cache-Control") == "no-store" && b &&
            b->status == 200 && b->body == html && m && m->status == 200 && m->body == js &&
            m->get_header_value("Content-Type") == "text/javascript") {
          ++right;
        }
      }
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(right.load(), kClients * kRequests);
  server.stop();
  server.stop();  // idempotent
  httplib::Client late("127.0.0.1", server.port());
  late.set_connection_timeout(1);
  EXPECT_FALSE(late.Get("/")) << "nothing answers once stopped";
  std::filesystem::remove_all(page);
}

TEST(ViewServer, SaysWhatIsMissingOrInUse) {
  const auto page = std::filesystem::temp_directory_path() / ("boogie-view-nopage-" + std::to_string(::getpid()));
  std::filesystem::create_directories(page);
  try {
    ViewServer server(page, "{}", 0);
    FAIL() << "a directory without index.html was served";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the viewer page is not built"), std::string::npos) << e.what();
  }
  std::ofstream(page / "index.html") << "<!doctype html>";
  ViewServer first(page, "{}", 0);
  try {
    ViewServer second(page, "{}", first.port());
    FAIL() << "a second server bound the port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first.port())), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(page);
}

}  // namespace
}  // namespace boogie::cli
