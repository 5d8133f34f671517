// mndq_mapgen: writes random valid maps (common/env/map_generator.h; docs/training.md
// "Generated maps"): one to a file or stdout, or --count of them, seeds --seed.., to a folder.
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/cli/cli.h"
#include "common/env/map_generator.h"
#include "common/util/files.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_int32(width, 20, "columns, 4..256");
DEFINE_int32(height, 20, "rows, 4..256");
DEFINE_double(density, 0.2, "share of the cells that are obstacles, [0, 0.6]");
DEFINE_string(shape, "blocks",
              "obstacles: blocks (rectangles 1..3 cells a side), scatter (single cells) or "
              "rooms (walls with doors)");
DEFINE_int32(targets, 3, "targets, 1..26, named a, b, c, ...");
DEFINE_int32(patrolmen, 1,
             "Ps to place, 0..16, each on its own phase of the patrol (0: one patrolman, at the "
             "exit)");
DEFINE_uint64(seed, 1, "seed of the map (the first one with --count)");
DEFINE_string(out, "", "the map file (default: stdout); with --count, the folder for the maps");
DEFINE_int32(count, 1,
             "when given (even =1): write this many maps, seeds --seed to --seed+count-1, into "
             "the folder --out as gen_<W>x<H>_s<seed>.txt");

namespace mndq {
namespace {

MapSpec SpecFromFlagsOrExit() {
  const MapSpec spec{.width = FLAGS_width,
                     .height = FLAGS_height,
                     .density = FLAGS_density,
                     .shape = FLAGS_shape,
                     .targets = FLAGS_targets,
                     .patrolmen = FLAGS_patrolmen,
                     .seed = FLAGS_seed};
  // ValidateSpec's messages start with the field, which is the flag of the same name.
  if (absl::Status s = ValidateSpec(spec); !s.ok()) {
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--", s.message())));
  }
  return spec;
}

// "<where>: 20x20, 3 targets, 1 patrolman, obstacles 20.0% (seed 1)".
std::string Summary(const std::string& where, const GridMap& map, uint64_t seed) {
  int obstacles = 0;
  for (uint8_t o : map.obstacle) obstacles += o;
  return absl::StrFormat("%s: %dx%d, %d targets, %d %s, obstacles %.1f%% (seed %d)", where,
                         map.width, map.height, map.NumTargets(), map.NumPatrolmen(),
                         map.NumPatrolmen() == 1 ? "patrolman" : "patrolmen",
                         100.0 * obstacles / map.NumCells(), seed);
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  ParseFlagsOrExit(argc, argv,
                   "writes random maps whose targets, exit and patrolman the robot can reach.\n"
                   "  mndq_mapgen --width=20 --height=20 --shape=rooms --seed=7 --out=map.txt\n"
                   "  mndq_mapgen --count=10 --out=maps/");
  google::InitGoogleLogging(argv[0]);
  MapSpec spec = SpecFromFlagsOrExit();
  const bool to_folder = !google::GetCommandLineFlagInfoOrDie("count").is_default;
  RequireFlag(FLAGS_count >= 1, "count", FLAGS_count, "must be >= 1");
  RequireFlag(FLAGS_seed <= std::numeric_limits<uint64_t>::max() - (FLAGS_count - 1), "count",
              FLAGS_count, "takes the seeds past 2^64 - 1 from --seed");
  std::error_code ec;
  if (to_folder) {
    RequireFlag(!FLAGS_out.empty(), "count", FLAGS_count, "needs --out, the folder for the maps");
    CreateFolderOrExit("out", FLAGS_out);
  } else if (!FLAGS_out.empty()) {
    RequireFlag(!std::filesystem::is_directory(FLAGS_out, ec), "out", FLAGS_out,
                "is a folder: give a file, or --count for a folder of maps");
    const std::string parent = std::filesystem::path(FLAGS_out).parent_path().string();
    if (!parent.empty()) CreateFolderOrExit("out", parent);
  }

  const uint64_t first_seed = spec.seed;
  for (int i = 0; i < FLAGS_count; ++i) {
    spec.seed = first_seed + i;
    absl::StatusOr<GridMap> map = GenerateMap(spec);
    ExitOnError(map.status(), DescribeSpec(spec));
    const std::string text = MapText(*map, DescribeSpec(spec));
    if (FLAGS_out.empty()) {  // the map on stdout, so what is said of it on stderr
      std::fputs(text.c_str(), stdout);
      std::fprintf(stderr, "%s\n", Summary("stdout", *map, spec.seed).c_str());
      continue;
    }
    const std::string path =
        to_folder ? (std::filesystem::path(FLAGS_out) / GeneratedMapFileName(spec)).string()
                  : FLAGS_out;
    ExitOnError(WriteTextFile(path, text));
    std::printf("%s\n", Summary(path, *map, spec.seed).c_str());
  }
  return 0;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
