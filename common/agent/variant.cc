#include "common/agent/variant.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace mndq {
namespace {

const std::vector<Variant>& AllVariants() {
  static const auto* variants = new std::vector<Variant>{
      {"mndq", true, true, true, true, true},
      {"exp1", true, true, false, true, true},
      {"exp2", true, false, false, true, true},
      {"exp3", false, false, false, true, false},
      {"qlearning", false, false, false, false, false},
      {"dynaq", false, false, false, true, false},
      {"qlearning_mne", true, true, true, false, true},
      {"ddpg", false, false, false, false, false, true},
  };
  return *variants;
}

}  // namespace

absl::StatusOr<Variant> VariantByName(absl::string_view name) {
  for (const Variant& v : AllVariants()) {
    if (v.name == name) return v;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("--algo=", name, ": unknown algorithm; one of ", VariantNames()));
}

std::string VariantNames() {
  std::vector<std::string> names;
  for (const Variant& v : AllVariants()) names.push_back(v.name);
  return absl::StrJoin(names, " ");
}

std::string LayeredVariantNames() {
  std::vector<std::string> names;
  for (const Variant& v : AllVariants()) {
    if (v.layered) names.push_back(v.name);
  }
  return absl::StrJoin(names, " ");
}

}  // namespace mndq
