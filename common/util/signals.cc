#include "common/util/signals.h"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

namespace mndq {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int) { g_stop.store(true); }

}  // namespace

const std::atomic<bool>& StopFlag() {
  static const bool installed = [] {
    struct sigaction sa = {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    return true;
  }();
  (void)installed;
  return g_stop;
}

ShutdownWatchdog::~ShutdownWatchdog() {
  std::thread([] {
    std::this_thread::sleep_for(std::chrono::seconds(10));
    static const char kMessage[] =
        "shutdown took more than 10 s (a DDS thread did not stop); exiting with code 1\n";
    (void)!write(2, kMessage, sizeof kMessage - 1);
    _exit(1);
  }).detach();
}

}  // namespace mndq
