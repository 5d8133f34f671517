// mndq_dashboard: a live web page of a run (docs/dashboard.md), read-only. It follows the run's
// learner as mndq_monitor does (its stats, its configuration, and its keyframes, on which it
// plays one greedy episode for the map view), and serves on 127.0.0.1 unless told otherwise:
//   /             the page (tools/dashboard/index.html, its charts drawn with Debian's Chart.js)
//   /api/state    everything the page shows, as one JSON document (DashboardState::Json)
//   /events       server-sent events: "update" with the state's update number at each change
//   /metrics      Prometheus's text format (DashboardState::Metrics)
//   /js/chart.min.js   /usr/share/javascript/chart.js/chart.min.js (libjs-chart.js)
// --run_dir=DIR serves a finished run from its folder (stats.csv, config.json, trajectory.csv,
// risk.csv, values.csv) instead. A bind address other than loopback needs the token it prints.
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "common/agent/agent_tables.h"
#include "common/cli/cli.h"
#include "common/cli/run_address_flags.h"
#include "common/run/run_files.h"
#include "common/run/run_setup.h"
#include "common/transport/dds_transport.h"
#include "common/util/data_files.h"
#include "common/util/files.h"
#include "common/util/signals.h"
#include "common/wire/wire.h"
#include "gflags/gflags.h"
#include "glog/logging.h"
#include "google/protobuf/util/json_util.h"
#include "httplib.h"
#include "tools/dashboard_state.h"
#include "tools/stats_watch.h"

DEFINE_int32(port, 8080, "the HTTP port (0: any free one, printed)");
DEFINE_string(bind, "127.0.0.1", "the address to serve on; any other than loopback needs a token");
DEFINE_string(run_dir, "", "serve a finished run from its folder instead of a live one");
DEFINE_double(policy_interval_s, 2,
              "play the greedy episode on the newest keyframe at most this often");

namespace mndq {
namespace {

constexpr const char* kChartJs = "/usr/share/javascript/chart.js/chart.min.js";

// A live run: the learner's stats, configuration and keyframes into `state`, until `stop`.
// False when the run's topics cannot be read.
bool FollowRun(DdsTransport* transport, DashboardState* state, const std::atomic<bool>& stop) {
  auto stats_reader = transport->CreateReader(Topic::kStats);
  auto config_reader = transport->CreateReader(Topic::kConfig);
  auto tables_reader = transport->CreateReader(Topic::kTables);
  if (!stats_reader.ok() || !config_reader.ok() || !tables_reader.ok()) {
    LOG(ERROR) << "cannot read the run's topics: "
               << (!stats_reader.ok()    ? stats_reader.status()
                   : !config_reader.ok() ? config_reader.status()
                                         : tables_reader.status());
    return false;
  }
  StatsFilter filter(stats_reader->get(), FLAGS_run_id);
  ConfigWatch configs(config_reader->get(), FLAGS_run_id);
  std::optional<proto::RunConfig> config;
  std::unique_ptr<RunSetup> setup;
  absl::Time last_stats = absl::InfiniteFuture(), last_policy = absl::InfinitePast();
  std::vector<Envelope> got;
  while (!stop.load()) {
    (*stats_reader)->Wait(absl::Milliseconds(100));
    configs.Poll();
    if (std::optional<proto::RunConfig> c = configs.Of(filter.learner());
        c && (!config || c->SerializeAsString() != config->SerializeAsString())) {
      absl::StatusOr<std::unique_ptr<RunSetup>> s = RunSetup::FromConfig(*c);
      if (s.ok()) {
        config = c;
        setup = std::move(*s);
        state->SetConfig(*c);
      }
    }
    got.clear();
    if ((*stats_reader)->Take(&got, 16).ok()) {
      for (const Envelope& e : got) {
        if (std::optional<proto::Stats> s = filter.Take(e)) {
          last_stats = absl::Now();
          state->AddStats(*s);
          state->SetSilent(absl::ZeroDuration(), false);
        }
      }
    }
    if (const absl::Duration quiet = absl::Now() - last_stats;
        Silent(quiet, config ? &*config : nullptr)) {
      state->SetSilent(absl::Trunc(quiet, absl::Seconds(1)),
                       !(*stats_reader)->OriginAlive(filter.learner()));
    }
    // The newest keyframe of the learner followed: one greedy episode on it, now and then.
    // (Left in the reader until then: it keeps the newest.)
    if (setup == nullptr || absl::Now() - last_policy < absl::Seconds(FLAGS_policy_interval_s)) {
      continue;
    }
    got.clear();
    if (!(*tables_reader)->Take(&got, 16).ok()) continue;
    for (auto e = got.rbegin(); e != got.rend(); ++e) {
      if (e->origin != filter.learner() || CheckLearnerEnvelope(*e, FLAGS_run_id)) continue;
      AgentTables tables(setup->layout());
      SnapshotInfo info;
      DropReason reason = DropReason::kDecode;
      if (!DecodeSnapshot(e->payload, &tables, &info, &reason)) continue;
      std::vector<TrajectoryStep> steps;
      setup->Evaluate(tables, config->seed() + info.version, 1, &steps);
      state->SetPolicy(info.version, TrajectoryCsv(steps, setup->map()),
                       RiskCsv(&tables, setup->risk_states()), ValuesCsv(&tables, setup->map()));
      last_policy = absl::Now();
      break;
    }
  }
  return true;
}

// A finished run from its folder: stats.csv's rows, config.json, and the greedy episode,
// risk table and value maps its learner wrote at its end.
absl::Status LoadRunDir(const std::string& dir, DashboardState* state) {
  absl::StatusOr<std::string> config_json = ReadFile(dir + "/config.json");
  if (!config_json.ok()) return config_json.status();
  proto::RunConfig config;
  if (!google::protobuf::util::JsonStringToMessage(*config_json, &config).ok()) {
    return absl::InvalidArgumentError(absl::StrCat(dir, "/config.json: not a run configuration"));
  }
  state->SetConfig(config);
  // Every row of stats.csv (none yet: no file), or the file's fault, naming its line.
  if (absl::StatusOr<std::string> csv = ReadFile(dir + "/stats.csv"); csv.ok()) {
    absl::StatusOr<std::vector<proto::Stats>> rows = ParseStatsCsv(*csv, dir + "/stats.csv");
    if (!rows.ok()) return rows.status();
    for (proto::Stats& s : *rows) {
      s.set_run_id(config.settings().run_id());
      state->AddStats(s);
    }
  }
  auto text = [&](const char* name) {
    absl::StatusOr<std::string> t = ReadFile(dir + "/" + name);
    return t.ok() ? *t : std::string();
  };
  // The final tables' (their version is not in the files).
  state->SetPolicy(std::nullopt, text("trajectory.csv"), text("risk.csv"), text("values.csv"));
  return absl::OkStatus();
}

bool Loopback(const std::string& address) {
  return address == "127.0.0.1" || address == "::1" || address == "localhost";
}

// The token's check, in time that does not depend on where a guess first differs.
bool SameToken(const std::string& given, const std::string& token) {
  unsigned diff = given.size() != token.size();
  for (size_t i = 0; i < token.size(); ++i) diff |= token[i] ^ (i < given.size() ? given[i] : 0);
  return diff == 0;
}

// Pages open on /events at once: each holds one of the server's threads.
constexpr int kMaxEventStreams = 8;
constexpr int kServerThreads = 16;

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  SetFlagHelp("run_id", "the run to show");
  ParseFlagsOrExit(argc, argv,
                   "a live web page of a distributed MNDQ run (read-only).\n"
                   "  mndq_dashboard --run_id=X [--port=8080]\n"
                   "  mndq_dashboard --run_dir=runs/X [--port=8080]");
  google::InitGoogleLogging(argv[0]);
  RequireFlag(FLAGS_port >= 0 && FLAGS_port <= 65535, "port", FLAGS_port, "must be 0 to 65535");
  RequireFlag(FLAGS_policy_interval_s > 0, "policy_interval_s", FLAGS_policy_interval_s,
              "must be > 0");
  if (FLAGS_run_dir.empty()) {
    ValidateRunAddressFlagsOrExit();
  } else if (!std::filesystem::is_directory(FLAGS_run_dir)) {
    ExitBadInput(
        absl::InvalidArgumentError(absl::StrCat("--run_dir=", FLAGS_run_dir, ": not a folder")));
  }
  absl::StatusOr<std::filesystem::path> page = FindDataFile("dashboard/index.html");
  if (!page.ok()) ExitOnError(page.status(), "the page");
  const std::atomic<bool>& stop = StopFlag();
  DashboardState state;
  state.SetRunId(FLAGS_run_id);
  std::unique_ptr<DdsTransport> transport;
  if (!FLAGS_run_dir.empty()) {
    if (absl::Status s = LoadRunDir(FLAGS_run_dir, &state); !s.ok()) ExitBadInput(s);
  } else {
    absl::StatusOr<std::unique_ptr<DdsTransport>> t =
        DdsTransport::Create(FLAGS_dds_domain, FLAGS_run_id);
    ExitOnError(t.status(), "DDS");
    transport = std::move(*t);
  }
  const ShutdownWatchdog watchdog;  // after the transport: it goes first
  // Off loopback, every request needs ?token=... (printed here, and in the page's links).
  std::string token;
  if (!Loopback(FLAGS_bind)) {
    std::random_device device;
    token = absl::StrCat(absl::Hex(uint64_t{device()} << 32 | device(), absl::kZeroPad16));
  }
  httplib::Server server;
  server.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
  server.set_keep_alive_timeout(1);  // an idle page connection frees its thread soon
  server.set_pre_routing_handler([&](const httplib::Request& req, httplib::Response& res) {
    if (token.empty() ? LoopbackHost(req.get_header_value("Host"))
                      : SameToken(req.get_param_value("token"), token)) {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    res.status = 403;
    res.set_content(token.empty() ? "only for pages of this machine's loopback (Host "
                                    "127.0.0.1, localhost or [::1])\n"
                                  : "a token is needed: ?token=<what mndq_dashboard printed>\n",
                    "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  const std::string page_path = page->string();
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    absl::StatusOr<std::string> html = ReadFile(page_path);
    if (!html.ok()) {
      res.status = 500;
      res.set_content(std::string(html.status().message()), "text/plain");
      return;
    }
    res.set_content(*html, "text/html; charset=utf-8");
  });
  server.Get("/js/chart.min.js", [](const httplib::Request&, httplib::Response& res) {
    absl::StatusOr<std::string> js = ReadFile(kChartJs);
    if (!js.ok()) {
      res.status = 404;
      res.set_content(absl::StrCat(kChartJs, ": install libjs-chart.js (deploy/setup.sh)"),
                      "text/plain");
      return;
    }
    res.set_header("Cache-Control", "max-age=3600");
    res.set_content(*js, "application/javascript");
  });
  server.Get("/api/state", [&](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(state.Json(), "application/json");
  });
  server.Get("/metrics", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(state.Metrics(), "text/plain; version=0.0.4");
  });
  std::atomic<int> streams{0};
  server.Get("/events", [&](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    if (streams.fetch_add(1) >= kMaxEventStreams) {
      streams.fetch_sub(1);
      res.status = 503;
      res.set_content(absl::StrCat(kMaxEventStreams, " pages follow this run already\n"),
                      "text/plain");
      return;
    }
    auto seen = std::make_shared<uint64_t>(~uint64_t{0});
    res.set_chunked_content_provider(
        "text/event-stream",
        [&state, &stop, seen](size_t, httplib::DataSink& sink) {
          if (stop.load()) return false;
          const uint64_t now = state.WaitForUpdate(*seen, absl::Seconds(1));
          // An update, or a comment line every second that keeps the connection open.
          const std::string event = now != *seen
                                        ? absl::StrCat("event: update\ndata: ", now, "\n\n")
                                        : std::string(": idle\n\n");
          *seen = now;
          return sink.write(event.data(), event.size());
        },
        [&streams](bool) { streams.fetch_sub(1); });
  });
  const int port = FLAGS_port == 0
                       ? server.bind_to_any_port(FLAGS_bind)
                       : (server.bind_to_port(FLAGS_bind, FLAGS_port) ? FLAGS_port : -1);
  if (port < 0) {
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat(
        "--bind=", FLAGS_bind, " --port=", FLAGS_port,
        ": cannot listen there (not an address of this machine, or the port is in use)")));
  }
  const std::string host = FLAGS_bind.find(':') != std::string::npos
                               ? absl::StrCat("[", FLAGS_bind, "]")  // IPv6
                               : FLAGS_bind;
  std::printf(
      "mndq_dashboard: %s on http://%s:%d/%s\n",
      FLAGS_run_dir.empty() ? absl::StrCat("run ", FLAGS_run_id).c_str() : FLAGS_run_dir.c_str(),
      host.c_str(), port, token.empty() ? "" : absl::StrCat("?token=", token).c_str());
  std::fflush(stdout);
  std::atomic<bool> http_done{false};
  std::thread http([&] {
    server.listen_after_bind();
    http_done = true;
  });
  bool followed = true;
  if (transport != nullptr) {
    followed = FollowRun(transport.get(), &state, stop);
  } else {
    while (!stop.load()) absl::SleepFor(absl::Milliseconds(100));
  }
  // stop() does nothing before the server runs: wait for that first.
  while (!server.is_running() && !http_done.load()) absl::SleepFor(absl::Milliseconds(10));
  server.stop();
  http.join();
  return followed ? 0 : kExitFailure;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
