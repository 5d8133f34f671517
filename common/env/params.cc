#include "common/env/params.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace mndq {
namespace {

// Values are printed as doubles, as the flags' messages always have been.
absl::Status Bad(absl::string_view flag, double value, absl::string_view rule) {
  return absl::InvalidArgumentError(absl::StrCat("--", flag, "=", value, ": ", rule));
}

}  // namespace

const std::vector<ParamInfo>& ParamTable() {
  static const std::vector<ParamInfo>* table = [] {
    auto* t = new std::vector<ParamInfo>;
#define MNDQ_PARAM_INFO(param_type, param_name, param_default, param_help, ...) \
  t->push_back({.flag = #param_name,                                            \
                .type = #param_type,                                            \
                .default_value = static_cast<double>(param_default),            \
                .help = param_help});
    MNDQ_TASK_PARAMS(MNDQ_PARAM_INFO)
#undef MNDQ_PARAM_INFO
#define MNDQ_PARAM_INFO(param_type, param_name, param_default, param_help, ...) \
  t->push_back({.flag = "ddpg_" #param_name,                                    \
                .type = #param_type,                                            \
                .default_value = static_cast<double>(param_default),            \
                .help = param_help});
    MNDQ_DDPG_PARAMS(MNDQ_PARAM_INFO)
#undef MNDQ_PARAM_INFO
    return t;
  }();
  return *table;
}

// Each parameter in the lists' order: the first that fails is the one reported.
#define MNDQ_PARAM_CHECK(flag_prefix, type, name, default_value, help, check, rule) \
  {                                                                                 \
    const auto v = p.name;                                                          \
    static_cast<void>(v); /* unused where `check` is `true` */                      \
    if (!(check)) return Bad(flag_prefix #name, static_cast<double>(v), rule);      \
  }
#define MNDQ_TASK_CHECK(...) MNDQ_PARAM_CHECK("", __VA_ARGS__)
#define MNDQ_DDPG_CHECK(...) MNDQ_PARAM_CHECK("ddpg_", __VA_ARGS__)

absl::Status ValidateParams(const Params& p) {
  MNDQ_TASK_PARAMS(MNDQ_TASK_CHECK)
  return ValidateDdpgParams(p.ddpg);
}

absl::Status ValidateDdpgParams(const DdpgParams& p) {
  MNDQ_DDPG_PARAMS(MNDQ_DDPG_CHECK)
  return absl::OkStatus();
}

#undef MNDQ_TASK_CHECK
#undef MNDQ_DDPG_CHECK
#undef MNDQ_PARAM_CHECK

const char* PatrolModeName(PatrolMode mode) {
  return mode == PatrolMode::kScripted ? "scripted" : "learned";
}

absl::Status ParsePatrolMode(absl::string_view text, PatrolMode* mode, absl::string_view flag) {
  if (text == "learned") {
    *mode = PatrolMode::kLearned;
  } else if (text == "scripted") {
    *mode = PatrolMode::kScripted;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, "=", text, ": must be learned or scripted"));
  }
  return absl::OkStatus();
}

Params ResolveParams(Params params, const GridMap& map) {
  if (params.sensing_range < 0) {
    params.sensing_range = static_cast<int>(std::floor(params.observation_radius));
  }
  if (params.max_steps == 0) params.max_steps = 4 * map.width * map.height;
  return params;
}

}  // namespace mndq
