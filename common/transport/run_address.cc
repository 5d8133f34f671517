#include "common/transport/run_address.h"

#include "absl/strings/str_cat.h"

namespace mndq {

absl::Status ValidateRunId(absl::string_view run_id) {
  if (run_id.empty()) return absl::InvalidArgumentError("--run_id is required");
  bool ok = !run_id.empty() && run_id.size() <= 64 && run_id[0] != '.';
  for (char c : run_id) {
    ok &= (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
          c == '_' || c == '-';
  }
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "--run_id=", run_id, ": must be 1-64 characters of A-Z a-z 0-9 . _ - (not starting with .)"));
}

absl::Status ValidateDdsDomain(int64_t domain) {
  if (domain >= 0 && domain <= kMaxDdsDomain) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("--dds_domain=", domain, ": must be in [0, ",
                                                 kMaxDdsDomain, "] (Cyclone's port mapping)"));
}

}  // namespace mndq
