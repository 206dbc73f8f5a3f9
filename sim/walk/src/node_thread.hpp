// A node of the walk in a thread of its own (the firmware on a virtual bus or SocketCAN, the
// fault-injecting proxy): it runs until stopped, and what it throws waits for the walk's thread
// to rethrow.
#pragma once

#include <atomic>
#include <exception>
#include <thread>
#include <utility>

namespace boogie::walk {

class NodeThread {
 public:
  NodeThread() = default;
  NodeThread(const NodeThread&) = delete;
  NodeThread& operator=(const NodeThread&) = delete;
  ~NodeThread() { stop(); }

  /// Runs `body(stop_flag)` in the thread.
  template <class Body>
  void start(Body body) {
    thread_ = std::thread([this, body = std::move(body)]() mutable {
      try {
        body(stop_);
      } catch (...) {
        error_ = std::current_exception();
        failed_ = true;  // after error_: the walk's thread reads error_ once it sees this
      }
    });
  }
  /// Sets the stop flag and waits for the thread to end.
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  bool failed() const { return failed_; }
  /// Rethrows what the thread threw, if it did.
  void rethrow() const {
    if (failed_) std::rethrow_exception(error_);
  }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace boogie::walk
