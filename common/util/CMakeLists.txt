# util: general helpers with no notion of the task (seeded random streams, whole-file reads
# and atomic writes, signal handling, a pool of worker threads). May use: Abseil only.
mndq_cc_library(NAME mndq_util
  SRCS data_files.cc files.cc memory.cc signals.cc worker_pool.cc
  DEPS Threads::Threads absl::function_ref absl::status absl::statusor absl::strings absl::str_format)
