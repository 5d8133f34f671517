// SIGINT and SIGTERM ask the process to stop: the first one sets the stop flag that every loop
// of the project polls; the process then finishes what it is doing and exits cleanly.
#ifndef MNDQ_COMMON_UTIL_SIGNALS_H_
#define MNDQ_COMMON_UTIL_SIGNALS_H_

#include <atomic>

namespace mndq {

// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>& StopFlag();

// Declared right after what may hang on destruction (a DDS participant): when it goes, it
// starts a timer that ends the process with exit code 1 and a message if what is destroyed
// after it takes more than 10 s. Cyclone can hang for ever joining a thread whose network
// interface vanished; a process must still stop.
class ShutdownWatchdog {
 public:
  ShutdownWatchdog() = default;
  ShutdownWatchdog(const ShutdownWatchdog&) = delete;
  ShutdownWatchdog& operator=(const ShutdownWatchdog&) = delete;
  ~ShutdownWatchdog();
};

}  // namespace mndq

#endif  // MNDQ_COMMON_UTIL_SIGNALS_H_
