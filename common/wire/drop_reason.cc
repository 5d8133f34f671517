#include "common/wire/drop_reason.h"

namespace mndq {

absl::string_view DropReasonName(DropReason reason) {
  switch (reason) {
#define MNDQ_DROP_REASON_CASE(enumerator, name, what) \
  case DropReason::enumerator:                        \
    return name;
    MNDQ_DROP_REASONS(MNDQ_DROP_REASON_CASE)
#undef MNDQ_DROP_REASON_CASE
  }
  return "";  // not a DropReason (a value cast from elsewhere)
}

std::optional<DropReason> DropReasonFromName(absl::string_view name) {
  for (DropReason reason : kAllDropReasons) {
    if (DropReasonName(reason) == name) return reason;
  }
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& out, DropReason reason) {
  return out << DropReasonName(reason);
}

}  // namespace mndq
