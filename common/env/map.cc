#include "common/env/map.h"

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/util/files.h"
#include "glog/logging.h"

namespace mndq {
namespace {

struct Located {
  Cell cell;
  int line = 0;
  int column = 0;
};

absl::Status Error(absl::string_view source, int line, int column, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(source, ":", line, ":", column, ": ", what));
}

// Cells reachable from `from` through free cells (4-neighbourhood).
std::vector<uint8_t> Reachable(const GridMap& map, Cell from) {
  std::vector<uint8_t> seen(map.NumCells(), 0);
  std::deque<Cell> queue{from};
  seen[map.Index(from)] = 1;
  constexpr int kDx[] = {0, 0, 1, -1};
  constexpr int kDy[] = {-1, 1, 0, 0};
  while (!queue.empty()) {
    Cell c = queue.front();
    queue.pop_front();
    for (int d = 0; d < 4; ++d) {
      Cell n{c.x + kDx[d], c.y + kDy[d]};
      if (map.IsFree(n) && !seen[map.Index(n)]) {
        seen[map.Index(n)] = 1;
        queue.push_back(n);
      }
    }
  }
  return seen;
}

}  // namespace

absl::StatusOr<GridMap> ParseMap(absl::string_view text, absl::string_view source) {
  GridMap map;
  map.source = std::string(source);
  std::optional<Located> robot, exit;
  std::vector<Located> patrols;
  std::vector<std::optional<Located>> targets(26);
  std::vector<absl::string_view> rows;
  std::vector<int> row_lines;  // 1-based file line of each row

  int line_no = 0;
  if (absl::StartsWith(text, "\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte-order mark
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty() && line.front() == ';') continue;
    if (line.find_first_not_of(" \t") == absl::string_view::npos) continue;
    // Characters first: a stray one (a trailing blank, say) is named where it stands.
    const size_t bad = line.find_first_not_of("#.REPabcdefghijklmnopqrstuvwxyz");
    if (bad != absl::string_view::npos) {
      const char ch = line[bad];
      std::string shown = (ch >= 0x20 && ch < 0x7f) ? absl::StrCat("'", std::string(1, ch), "'")
                                                    : absl::StrCat("byte ", int(uint8_t(ch)));
      return Error(
          source, line_no, static_cast<int>(bad) + 1,
          absl::StrCat("unknown character ", shown, " (expected # . R E P or a target a-z)"));
    }
    if (!rows.empty() && line.size() != rows.front().size()) {
      const int column = static_cast<int>(std::min(line.size(), rows.front().size())) + 1;
      return Error(source, line_no, column,
                   absl::StrCat("ragged row: ", line.size(), " cells, but the first row has ",
                                rows.front().size()));
    }
    rows.push_back(line);
    row_lines.push_back(line_no);
  }
  if (rows.empty()) return Error(source, 1, 1, "map has no rows");

  map.width = static_cast<int>(rows.front().size());
  map.height = static_cast<int>(rows.size());
  if (map.NumCells() > kMaxMapCells) {
    return Error(source, row_lines.front(), 1,
                 absl::StrCat("map is ", map.width, "x", map.height, ", more than ", kMaxMapCells,
                              " cells"));
  }
  map.obstacle.assign(map.NumCells(), 0);

  auto place = [&](std::optional<Located>& slot, Located here,
                   absl::string_view what) -> absl::Status {
    if (slot) {
      return Error(
          source, here.line, here.column,
          absl::StrCat("duplicate ", what, " (first at ", slot->line, ":", slot->column, ")"));
    }
    slot = here;
    return absl::OkStatus();
  };

  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const char ch = rows[y][x];
      const Located here{{x, y}, row_lines[y], x + 1};
      absl::Status placed;
      if (ch == '#') {
        map.obstacle[map.Index({x, y})] = 1;
      } else if (ch == '.') {
      } else if (ch == 'R') {
        placed = place(robot, here, "robot start 'R'");
      } else if (ch == 'E') {
        placed = place(exit, here, "exit 'E'");
      } else if (ch == 'P') {
        if (static_cast<int>(patrols.size()) == kMaxPatrolmen) {
          return Error(source, here.line, here.column,
                       absl::StrCat("more than ", kMaxPatrolmen, " patrolmen 'P'"));
        }
        patrols.push_back(here);
      } else if (ch >= 'a' && ch <= 'z') {
        placed = place(targets[ch - 'a'], here, absl::StrCat("target '", std::string(1, ch), "'"));
      } else {
        LOG(FATAL) << "unknown character passed the first check: " << int(ch);
      }
      if (!placed.ok()) return placed;
    }
  }
  const int first_line = row_lines.front();
  if (!robot) return Error(source, first_line, 1, "map has no robot start 'R'");
  if (!exit) return Error(source, first_line, 1, "map has no exit 'E'");

  map.robot_start = robot->cell;
  map.exit = exit->cell;
  for (int t = 0; t < 26; ++t) {
    if (!targets[t]) continue;
    map.targets.push_back(targets[t]->cell);
    map.target_letters.push_back(static_cast<char>('a' + t));
  }
  for (const Located& p : patrols) map.patrol_starts.push_back(p.cell);
  if (patrols.empty() && !map.targets.empty()) map.patrol_starts.push_back(exit->cell);

  const std::vector<uint8_t> reach = Reachable(map, map.robot_start);
  auto check_reachable = [&](const Located& at, absl::string_view what) -> absl::Status {
    if (reach[map.Index(at.cell)]) return absl::OkStatus();
    return Error(source, at.line, at.column,
                 absl::StrCat(what, " cannot be reached from the robot start"));
  };
  for (int t = 0; t < 26; ++t) {
    if (!targets[t]) continue;
    absl::Status s =
        check_reachable(*targets[t], absl::StrCat("target '", std::string(1, char('a' + t)), "'"));
    if (!s.ok()) return s;
  }
  if (absl::Status s = check_reachable(*exit, "exit 'E'"); !s.ok()) return s;
  for (const Located& p : patrols) {
    if (absl::Status s = check_reachable(p, "patrolman start 'P'"); !s.ok()) return s;
  }
  return map;
}

absl::StatusOr<GridMap> LoadMapFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseMap(*text, path);
}

std::string RenderMap(const GridMap& map, Cell robot, const std::vector<Cell>& patrols,
                      uint32_t collected) {
  std::string out;
  out.reserve((map.width + 1) * map.height);
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const Cell c{x, y};
      char ch = map.obstacle[map.Index(c)] ? '#' : '.';
      if (c == map.exit) ch = 'E';
      for (int t = 0; t < map.NumTargets(); ++t) {
        if (map.targets[t] == c && !(collected >> t & 1u)) ch = map.target_letters[t];
      }
      const bool has_patrol =
          map.HasPatrolman() && std::find(patrols.begin(), patrols.end(), c) != patrols.end();
      if (c == robot && has_patrol) {
        ch = 'X';
      } else if (c == robot) {
        ch = 'R';
      } else if (has_patrol) {
        ch = 'P';
      }
      out.push_back(ch);
    }
    out.push_back('\n');
  }
  return out;
}

std::string DescribeMap(const GridMap& map) {
  const int obstacles =
      static_cast<int>(std::count(map.obstacle.begin(), map.obstacle.end(), uint8_t{1}));
  std::string letters(map.target_letters.begin(), map.target_letters.end());
  const int n = map.NumTargets(), p = map.NumPatrolmen();
  return absl::StrCat(
      map.source, ": ", map.width, "x", map.height, ", ", n, n == 1 ? " target" : " targets",
      n == 0 ? ""
             : absl::StrCat(
                   " (",
                   absl::StrJoin(letters, " ", [](std::string* out, char c) { out->push_back(c); }),
                   ")"),
      ", ", p, p == 1 ? " patrolman" : " patrolmen", ", ", obstacles,
      obstacles == 1 ? " obstacle" : " obstacles", ", R (", map.robot_start.x, ",",
      map.robot_start.y, "), E (", map.exit.x, ",", map.exit.y, ")");
}

}  // namespace mndq
