#include "common/util/data_files.h"

#include "absl/strings/str_cat.h"

namespace mndq {

std::filesystem::path DataDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return (exe.parent_path() / ".." / "share" / "mndq").lexically_normal();
}

absl::StatusOr<std::filesystem::path> FindDataFile(const std::string& relative) {
  const std::filesystem::path path = DataDir() / relative;
  std::error_code ec;
  if (!path.empty() && std::filesystem::exists(path, ec)) return path;
  return absl::NotFoundError(absl::StrCat(path.string(), " not found (", relative,
                                          " is installed beside the binaries, in ../share/mndq)"));
}

std::string ResolveMapPath(const std::string& path) {
  std::error_code ec;
  if (path.empty() || std::filesystem::exists(path, ec)) return path;
  const std::string name = std::filesystem::path(path).filename().string();
  if (name.empty()) return path;
  absl::StatusOr<std::filesystem::path> bundled = FindDataFile("maps/" + name);
  return bundled.ok() ? bundled->string() : path;
}

}  // namespace mndq
