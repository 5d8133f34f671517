#include "common/cli/cli.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/run/run_folder.h"
#include "common/util/files.h"
#include "gflags/gflags.h"

namespace mndq {
namespace {

std::string& ProgramName() {
  static auto* name = new std::string("mndq");
  return *name;
}

// Flag name → the text --help shows for it in this binary (SetFlagHelp).
std::map<std::string, std::string, std::less<>>& HelpOverrides() {
  static auto* overrides = new std::map<std::string, std::string, std::less<>>;
  return *overrides;
}

bool IsBoolFlag(const std::string& name) {
  google::CommandLineFlagInfo info;
  return google::GetCommandLineFlagInfo(name.c_str(), &info) && info.type == "bool";
}

bool FlagExists(const std::string& name) {
  google::CommandLineFlagInfo info;
  return google::GetCommandLineFlagInfo(name.c_str(), &info);
}

}  // namespace

void SetFlagHelp(absl::string_view flag, absl::string_view help) {
  HelpOverrides()[std::string(flag)] = std::string(help);
}

void ExitBadInput(const absl::Status& status) {
  std::fprintf(stderr, "%s: %s\n", ProgramName().c_str(), std::string(status.message()).c_str());
  std::exit(kExitBadInput);
}

void PrintMapLine(const GridMap& map) {
  std::fprintf(stderr, "map %s\n", DescribeMap(map).c_str());
}

void ExitOnError(const absl::Status& status, absl::string_view what) {
  if (status.ok()) return;
  std::fprintf(stderr, "%s: %s%s%s\n", ProgramName().c_str(), std::string(what).c_str(),
               what.empty() ? "" : ": ", std::string(status.message()).c_str());
  std::exit(kExitFailure);
}

void CreateFolderOrExit(absl::string_view flag, const std::string& dir) {
  // CreateRunFolder's message starts with the folder.
  if (absl::Status s = CreateRunFolder(dir); !s.ok()) {
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--", flag, "=", s.message())));
  }
}

void PrintHelp(const std::string& usage) {
  std::printf("%s: %s\n\nflags:\n", ProgramName().c_str(), usage.c_str());
  std::vector<google::CommandLineFlagInfo> all;
  google::GetAllFlags(&all);
  std::vector<google::CommandLineFlagInfo> flags;
  for (const auto& f : all) {
    // The project's own flags: defined in its tools/, learner/, actor/ or common/ sources.
    const bool ours =
        absl::StrContains(f.filename, "tools/") || absl::StrContains(f.filename, "learner/") ||
        absl::StrContains(f.filename, "actor/") || absl::StrContains(f.filename, "common/");
    if (ours) flags.push_back(f);
  }
  // The algorithm flags (common/cli/run_flags.cc) first, then the binary's own together with
  // the shared ones of common/cli/run_address_flags.h, each group by name.
  auto group = [](const google::CommandLineFlagInfo& f) {
    return absl::EndsWith(f.filename, "common/cli/run_flags.cc") ? 0 : 1;
  };
  std::sort(flags.begin(), flags.end(), [&](const auto& a, const auto& b) {
    return std::make_pair(group(a), a.name) < std::make_pair(group(b), b.name);
  });
  for (const auto& f : flags) {
    std::string shown = f.default_value;
    if (f.type == "string") shown = "\"" + shown + "\"";
    if (f.type == "double") shown = absl::StrFormat("%g", std::stod(f.default_value));
    const auto help = HelpOverrides().find(f.name);
    std::printf("  --%s (%s, default %s)\n      %s\n", f.name.c_str(), f.type.c_str(),
                shown.c_str(),
                (help == HelpOverrides().end() ? f.description : help->second).c_str());
  }
}

namespace {

// Sets --name=value or exits 2; `where` prefixes the message ("f.flags:3: " in a flagfile).
void SetFlagOrExit(const std::string& name, const std::string& value, const std::string& where,
                   int depth);

// --flagfile=FILE (gflags' own format: one --name=value a line, # comments): each line set as
// if given on the command line, in order, its errors naming the file and line.
void ReadFlagfileOrExit(const std::string& path, int depth) {
  if (depth > 8) {
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat("--flagfile=", path, ": flagfiles nested deeper than 8")));
  }
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) {
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat("--flagfile=", path, ": ", text.status().message())));
  }
  int number = 0;
  for (absl::string_view line : absl::StrSplit(*text, '\n')) {
    ++number;
    line = absl::StripAsciiWhitespace(line);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = absl::StrCat(path, ":", number, ": ");
    if (line.size() < 2 || line[0] != '-') {
      ExitBadInput(absl::InvalidArgumentError(
          absl::StrCat(where, "'", line, "' is not a flag (one --name=value a line)")));
    }
    std::string body(line.substr(line[1] == '-' ? 2 : 1));
    const size_t eq = body.find('=');
    std::string name = body.substr(0, eq),
                value = eq == std::string::npos ? "" : body.substr(eq + 1);
    if (eq == std::string::npos) {
      if (IsBoolFlag(name)) {
        value = "true";
      } else if (absl::StartsWith(name, "no") && IsBoolFlag(name.substr(2))) {
        name = name.substr(2);
        value = "false";
      } else if (FlagExists(name)) {
        ExitBadInput(absl::InvalidArgumentError(absl::StrCat(where, "--", name, " needs a value")));
      }
    }
    SetFlagOrExit(name, value, where, depth);
  }
}

void SetFlagOrExit(const std::string& name, const std::string& value, const std::string& where,
                   int depth) {
  if (name == "flagfile") return ReadFlagfileOrExit(value, depth + 1);
  if (!FlagExists(name)) {
    ExitBadInput(
        absl::InvalidArgumentError(absl::StrCat(where, "unknown flag --", name, " (see --help)")));
  }
  if (google::SetCommandLineOption(name.c_str(), value.c_str()).empty()) {
    google::CommandLineFlagInfo info;
    google::GetCommandLineFlagInfo(name.c_str(), &info);
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat(where, "--", name, "=", value, ": not a valid ", info.type)));
  }
}

}  // namespace

void ParseFlagsOrExit(int argc, char** argv, const std::string& usage) {
  std::string program = argv[0];
  if (const size_t slash = program.rfind('/'); slash != std::string::npos) {
    program = program.substr(slash + 1);
  }
  ProgramName() = program;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-help" || arg == "-h" || arg == "--helpshort") {
      PrintHelp(usage);
      std::exit(0);
    }
    if (arg.size() < 2 || arg[0] != '-') {
      ExitBadInput(absl::InvalidArgumentError(
          absl::StrCat("unexpected argument '", arg, "' (flags look like --name=value)")));
    }
    std::string body = arg.substr(arg[1] == '-' ? 2 : 1);
    std::string name = body, value;
    bool has_value = false;
    if (const size_t eq = body.find('='); eq != std::string::npos) {
      name = body.substr(0, eq);
      value = body.substr(eq + 1);
      has_value = true;
    }
    if (!has_value) {
      if (IsBoolFlag(name)) {
        value = "true";
      } else if (absl::StartsWith(name, "no") && IsBoolFlag(name.substr(2))) {
        name = name.substr(2);
        value = "false";
      } else if ((FlagExists(name) || name == "flagfile") && i + 1 < argc) {
        value = argv[++i];
      } else if (FlagExists(name)) {
        ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--", name, " needs a value")));
      }
    }
    SetFlagOrExit(name, value, "", 0);
  }
}

}  // namespace mndq
