// SIGINT and SIGTERM ask the process to stop: the first one sets the stop flag that every loop
// of the project polls; the process then finishes what it is doing and exits cleanly.
#ifndef MNDQ_COMMON_SIGNALS_H_
#define MNDQ_COMMON_SIGNALS_H_

#include <atomic>

namespace mndq {

// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>& StopFlag();

}  // namespace mndq

#endif  // MNDQ_COMMON_SIGNALS_H_
