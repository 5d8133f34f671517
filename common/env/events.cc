#include "common/env/events.h"

namespace mndq {

std::string DescribeEvents(const StepEvents& e, const char* letters) {
  std::string out;
  auto add = [&out](const std::string& what) {
    if (!out.empty()) out += '+';
    out += what;
  };
  if (e.bump) add("bump");
  if (e.caught) add("caught");
  if (e.collected) add(std::string("target:") + letters[e.entered_target]);
  if (e.success) {
    add("success");
  } else if (e.entered_exit) {
    add("exit");
  }
  if (e.timeout) add("timeout");
  if (e.approached) add("approached");
  return out.empty() ? "-" : out;
}

}  // namespace mndq
