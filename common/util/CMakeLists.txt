# util: general helpers with no notion of the task (seeded random streams, whole-file reads
# and atomic writes, signal handling). May use: Abseil only.
mndq_cc_library(NAME mndq_util
  SRCS data_files.cc files.cc signals.cc
  DEPS absl::status absl::statusor absl::strings absl::str_format)
