#include "common/transport/run_address.h"

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"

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

namespace {
constexpr absl::string_view kActorInfix = ".actor-";
}  // namespace

std::string ActorPartition(absl::string_view run_id, uint32_t actor_id) {
  return absl::StrCat(run_id, kActorInfix, actor_id);
}

std::string AnyActorPartition(absl::string_view run_id) {
  return absl::StrCat(run_id, kActorInfix, "*");
}

std::optional<uint32_t> ActorOfPartition(absl::string_view run_id, absl::string_view partition) {
  if (!absl::ConsumePrefix(&partition, run_id) || !absl::ConsumePrefix(&partition, kActorInfix)) {
    return std::nullopt;
  }
  // Only the form ActorPartition writes: digits, no sign, no leading zero, no wildcard.
  if (partition.empty() || partition.size() > 10 || (partition[0] == '0' && partition.size() > 1)) {
    return std::nullopt;
  }
  for (char c : partition) {
    if (c < '0' || c > '9') return std::nullopt;
  }
  uint32_t id = 0;
  if (!absl::SimpleAtoi(partition, &id) || id == UINT32_MAX) return std::nullopt;
  return id;
}

}  // namespace mndq
