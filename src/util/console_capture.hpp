// Catches what a library logs through console_bridge (urdfdom, rosbag) while a call runs, in place of
// console_bridge's bare lines on stderr, so that its words reach our messages with the file they
// belong to. console_bridge keeps one current and one "previous" handler, process-wide, and restoring
// swaps them: so the handler installed is one that lives as long as the process and hands anything
// logged outside a capture to the handler it replaced. One capture at a time (a process-wide lock).
// C++17 as well as C++20 (ros_bag_io.cpp includes it).
#pragma once

#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include <console_bridge/console.h>

namespace contactfuse {

class ConsoleBridgeCapture {
 public:
  /// Keeps the first `max_texts` messages of level warning and above; the rest are counted.
  explicit ConsoleBridgeCapture(std::size_t max_texts = 8) : lock_(mutex()), max_texts_(max_texts) {
    Forwarder& f = forwarder();
    previous_ = console_bridge::getOutputHandler();
    previous_level_ = console_bridge::getLogLevel();
    f.forward = previous_ == &f ? f.forward : previous_;
    f.capture = this;
    console_bridge::useOutputHandler(&f);
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  }
  ~ConsoleBridgeCapture() {
    Forwarder& f = forwarder();
    f.capture = nullptr;
    console_bridge::useOutputHandler(previous_);  // the "previous" slot now holds the forwarder: it lives on
    console_bridge::setLogLevel(previous_level_);
  }
  ConsoleBridgeCapture(const ConsoleBridgeCapture&) = delete;
  ConsoleBridgeCapture& operator=(const ConsoleBridgeCapture&) = delete;

  /// What was logged, each without its trailing newline.
  [[nodiscard]] const std::vector<std::string>& texts() const { return texts_; }
  [[nodiscard]] std::size_t uncounted() const { return more_; }  ///< messages beyond max_texts

 private:
  struct Forwarder : console_bridge::OutputHandler {
    ConsoleBridgeCapture* capture = nullptr;  // set while a call captures
    console_bridge::OutputHandler* forward = nullptr;
    void log(const std::string& text, console_bridge::LogLevel level, const char* file, int line) override {
      if (capture != nullptr) {
        if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN) return;
        if (capture->texts_.size() >= capture->max_texts_) {
          ++capture->more_;
          return;
        }
        std::string t = text;
        while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
        capture->texts_.push_back(std::move(t));
      } else if (forward != nullptr && forward != this) {
        forward->log(text, level, file, line);
      }
    }
  };
  static Forwarder& forwarder() {
    static Forwarder* f = new Forwarder;  // never destroyed: console_bridge may point at it to the end
    return *f;
  }
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }

  std::lock_guard<std::mutex> lock_;
  std::size_t max_texts_;
  console_bridge::OutputHandler* previous_ = nullptr;
  console_bridge::LogLevel previous_level_ = console_bridge::CONSOLE_BRIDGE_LOG_ERROR;
  std::vector<std::string> texts_;
  std::size_t more_ = 0;
};

}  // namespace contactfuse
