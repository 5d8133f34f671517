#!/usr/bin/python3
"""mndq_dashboard on a live run (issue 15), in a real browser and scraped by a real Prometheus.

A learner and two actors on scene2_20x20; mndq_dashboard on a free loopback port; one page
open in headless Chromium (tests/deploy/browser.py) for the whole test. Checked: the page
renders, its figures are those of the learner's stats message of the same table version (as
`mndq_monitor --json` printed it), its charts, map, risk and value maps have drawn; Prometheus
(Debian's, started here on loopback with a scrape configuration) has the run's series and they
rise; the learner killed with SIGKILL, the page says it is silent and gone; resumed from its
checkpoint, the page follows it (epoch 1) and matches its stats again; a standby of it that
takes over when it is killed is followed too (epoch 2); SIGTERM with the page open stops the
dashboard; off loopback every route needs the token; --run_dir shows the finished run. Screenshots in
$MNDQ_SCREENSHOTS (default: the test's temporary folder).
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request

sys.path.insert(0, os.path.dirname(__file__))
from browser import Browser, free_port  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.path.join(ROOT, "build", "bin")
tmp = tempfile.mkdtemp(prefix="dashboard_test_")
shots = os.environ.get("MNDQ_SCREENSHOTS", tmp)
run = f"dashtest-{os.getpid()}"
domain = str(60 + os.getpid() % 30)  # not the other tests' domains (0, 17, 100-219)
env = dict(os.environ, CYCLONEDDS_URI="file://" + os.path.join(ROOT, "deploy", "cyclonedds.xml"))
started = []


def start(name, *args):
    log = open(os.path.join(tmp, name + ".log"), "w")
    p = subprocess.Popen(list(args), stdout=log, stderr=subprocess.STDOUT, env=env, cwd=ROOT)
    started.append(p)
    return p


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    for name in ("learner", "resumed", "dashboard", "prometheus"):
        path = os.path.join(tmp, name + ".log")
        if os.path.exists(path):
            print(f"--- {name}.log", file=sys.stderr)
            print("".join(open(path).readlines()[-5:]), file=sys.stderr)
    sys.exit(1)


def learner(name, *extra):
    return start(name, os.path.join(BIN, "mndq_learner"), f"--run_id={run}", f"--dds_domain={domain}",
                 "--stats_interval_ms=250", "--checkpoint_interval_s=1", *extra)


def monitor_rows():
    rows = []
    for line in open(os.path.join(tmp, "monitor.jsonl")):
        try:
            rows.append(json.loads(line))
        except ValueError:
            pass
    return rows


def matches_monitor(b):
    """The page's figures are those of one stats message the monitor printed."""
    # One evaluation: the page re-renders at every stats message (every 250 ms).
    version, shown, episodes = (int(v) for v in b.eval(
        "[document.body.dataset.tableVersion, "
        "document.getElementById('transitions_total').dataset.value, "
        "document.getElementById('episodes_total').dataset.value]"))
    time.sleep(0.5)  # the monitor prints the same message within its poll
    same = [r for r in monitor_rows() if r["table_version"] == version]
    if not any(r["transitions_total"] == shown and r["episodes_total"] == episodes for r in same):
        fail(f"the page shows version {version}, transitions {shown}, episodes {episodes}; the "
             f"monitor's rows of that version: {[(r['transitions_total'], r['episodes_total']) for r in same]}")
    return version, shown


def prometheus_value(port, query):
    url = f"http://127.0.0.1:{port}/api/v1/query?" + urllib.parse.urlencode({"query": query})
    with urllib.request.urlopen(url, timeout=5) as r:
        result = json.load(r)["data"]["result"]
    return result


def main():
    learner("learner", "--map=deploy/maps/scene2_20x20.txt", "--max_episodes=1000000000",
            "--max_seconds=300", f"--out={tmp}/run")
    for i in (0, 1):
        start(f"actor{i}", os.path.join(BIN, "mndq_actor"), f"--run_id={run}",
              f"--dds_domain={domain}", f"--actor_id={i}", "--orphan_timeout_s=60")
    start("monitor", "/bin/sh", "-c",
          f"exec {BIN}/mndq_monitor --run_id={run} --dds_domain={domain} --json --timeout_s=60 "
          f"> {tmp}/monitor.jsonl")
    port = free_port()
    dashboard = start("dashboard", os.path.join(BIN, "mndq_dashboard"), f"--run_id={run}",
                      f"--dds_domain={domain}", f"--port={port}", "--policy_interval_s=1")
    url = f"http://127.0.0.1:{port}/"
    deadline = time.time() + 20
    while time.time() < deadline:
        try:
            urllib.request.urlopen(url + "api/state", timeout=2).read()
            break
        except OSError:
            time.sleep(0.2)
    else:
        fail("the dashboard did not answer within 20 s")
    # DNS rebinding: a request naming another host (a page of another site whose name
    # resolves to 127.0.0.1) is refused on every route; localhost is served.
    for path in ("", "api/state", "events", "metrics"):
        try:
            urllib.request.urlopen(urllib.request.Request(
                url + path, headers={"Host": f"rebind.example:{port}"}), timeout=5)
            fail(f"/{path} answered a request for Host rebind.example")
        except urllib.error.HTTPError as e:
            if e.code != 403:
                fail(f"/{path} for Host rebind.example: HTTP {e.code}, not 403")
    urllib.request.urlopen(f"http://localhost:{port}/api/state", timeout=5).read()
    print("Host: another name refused (403) on every route, localhost served")

    b = Browser()
    try:
        b.open(url)
        b.wait("+document.body.dataset.transitions > 0", 30, "the page showing training")
        b.wait("document.getElementById('subtitle').textContent.includes('scene2_20x20')", 10,
               "the run's configuration in the header")
        b.wait("+document.getElementById('chart_rate').dataset.points >= 4 && "
               "+document.getElementById('chart_curves').dataset.points >= 4", 20,
               "the charts drawing the stats")
        b.wait("(document.getElementById('map').dataset.drawn || '').startsWith('20x20')", 20,
               "the map with the greedy episode")
        b.wait("+document.getElementById('risk').dataset.drawn > 0", 10, "the risk table")
        b.wait("document.querySelectorAll('#actors tbody tr').length == 2", 10, "two actor rows")
        b.wait("document.getElementById('eval_success').dataset.value !== undefined", 20,
               "the background greedy evaluation")
        version, shown = matches_monitor(b)
        print(f"live: page at table version {version}, transitions {shown}: as the monitor")
        b.screenshot(os.path.join(shots, "dashboard.png"))

        # Prometheus scraping /metrics every second.
        prom_port = free_port()
        config = os.path.join(tmp, "prometheus.yml")
        with open(config, "w") as f:
            f.write("global:\n  scrape_interval: 1s\nscrape_configs:\n  - job_name: mndq\n"
                    f"    static_configs:\n      - targets: ['127.0.0.1:{port}']\n")
        start("prometheus", "/usr/bin/prometheus", f"--config.file={config}",
              f"--storage.tsdb.path={tmp}/tsdb", f"--web.listen-address=127.0.0.1:{prom_port}")
        first = None
        deadline = time.time() + 40
        while time.time() < deadline:
            try:
                r = prometheus_value(prom_port, f'mndq_transitions_total{{run_id="{run}"}}')
                if r:
                    value = float(r[0]["value"][1])
                    if first is None:
                        first = value
                    elif value > first:
                        break
            except OSError:
                pass
            time.sleep(1)
        else:
            fail(f"Prometheus: mndq_transitions_total did not rise (first {first})")
        actors = prometheus_value(prom_port, f'mndq_actor_alive{{run_id="{run}"}}')
        if sorted(a["metric"]["actor"] for a in actors) != ["0", "1"]:
            fail(f"Prometheus: mndq_actor_alive series {actors}")
        planning = prometheus_value(prom_port, f'rate(mndq_planning_updates_total{{run_id="{run}"}}[5s])')
        if not planning or float(planning[0]["value"][1]) <= 0:
            fail(f"Prometheus: no planning rate {planning}")
        print(f"prometheus: transitions {first:.0f} -> {value:.0f}, actors {len(actors)}, "
              f"planning {float(planning[0]['value'][1]):.0f}/s")

        # The learner killed: said silent and gone; then resumed from its checkpoint.
        time.sleep(1.5)  # a checkpoint (every second)
        started[0].send_signal(signal.SIGKILL)
        started[0].wait()
        b.wait("+document.getElementById('banner').dataset.silent > 0 && "
               "document.getElementById('banner').textContent.includes('gone')", 20,
               "the page saying the learner is silent and gone")
        print("killed: " + b.eval("document.getElementById('banner').textContent"))
        b.screenshot(os.path.join(shots, "dashboard_silent.png"))
        if dashboard.poll() is not None:
            fail("the dashboard exited with the learner")
        resumed = learner("resumed", f"--resume={tmp}/run")
        b.wait("document.getElementById('table_version').textContent.includes('epoch 1') && "
               "+document.getElementById('banner').dataset.silent == 0", 40,
               "the page following the resumed learner")
        b.wait("+document.getElementById('chart_rate').dataset.points >= 3", 20,
               "the charts of the resumed learner")
        version, shown = matches_monitor(b)
        print(f"resumed: page at table version {version} (epoch 1), transitions {shown}: as the monitor")

        # A standby of the resumed learner; the resumed one killed: the standby takes over (a
        # higher epoch) and the page follows it.
        standby = learner("standby", "--standby", f"--out={tmp}/standby")
        deadline = time.time() + 20
        while "took the tables of learner" not in open(os.path.join(tmp, "standby.log")).read():
            if time.time() > deadline:
                fail("the standby took no tables")
            time.sleep(0.2)
        resumed.send_signal(signal.SIGKILL)
        resumed.wait()
        b.wait("document.getElementById('table_version').textContent.includes('epoch 2') && "
               "+document.getElementById('banner').dataset.silent == 0", 40,
               "the page following the standby that took over")
        time.sleep(1)
        version, shown = matches_monitor(b)
        print(f"standby: took over, page at table version {version} (epoch 2), transitions {shown}: "
              "as the monitor")

        # Stopped with the page still open on /events: it exits at once, with 0.
        t0 = time.time()
        dashboard.send_signal(signal.SIGTERM)
        try:
            rc = dashboard.wait(5)
        except subprocess.TimeoutExpired:
            fail("the dashboard did not stop within 5 s of SIGTERM with a page open")
        if rc != 0:
            fail(f"the dashboard exited {rc} on SIGTERM")
        print(f"stopped: exit 0 {time.time() - t0:.1f} s after SIGTERM, a page open")

        # Off loopback (127.0.0.2): every request needs the token it printed, the page too.
        token_port = free_port()
        start("token", os.path.join(BIN, "mndq_dashboard"), f"--run_id={run}",
              f"--dds_domain={domain}", "--bind=127.0.0.2", f"--port={token_port}")
        deadline = time.time() + 10
        printed = ""
        while "?token=" not in printed and time.time() < deadline:
            time.sleep(0.2)
            printed = open(os.path.join(tmp, "token.log")).read()
        if "?token=" not in printed:
            fail(f"the dashboard on 127.0.0.2 printed no token: {printed}")
        token = printed.split("?token=")[1].split()[0]
        for path in ("api/state", "metrics", "js/chart.min.js", ""):
            try:
                urllib.request.urlopen(f"http://127.0.0.2:{token_port}/{path}", timeout=5)
                fail(f"/{path} answered without the token")
            except urllib.error.HTTPError as e:
                if e.code != 403:
                    fail(f"/{path} without the token: HTTP {e.code}, not 403")
        b.open(f"http://127.0.0.2:{token_port}/?token={token}")
        b.wait("+document.getElementById('chart_rate').dataset.points > 0", 20,
               "the page with the token drawing its charts")
        print("token: 403 without it on every route; the page with it draws")

        # The finished run from its folder (--run_dir): the standby's, which ended the run.
        standby.send_signal(signal.SIGTERM)
        standby.wait(30)
        folder_port = free_port()
        start("folder", os.path.join(BIN, "mndq_dashboard"), f"--run_dir={tmp}/standby",
              f"--port={folder_port}")
        deadline = time.time() + 10
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{folder_port}/api/state") as r:
                    state = json.load(r)
                break
            except OSError:
                if time.time() > deadline:
                    fail("the --run_dir dashboard did not answer")
                time.sleep(0.2)
        rows = len(state["history"]["rows"])
        epochs = {r[1] for r in state["history"]["rows"]}
        if rows < 5 or 2 not in epochs or not state["policy"]["trajectory_csv"].startswith("step,"):
            fail(f"--run_dir: {rows} rows, epochs {epochs}, policy {str(state['policy'])[:80]}")
        b.open(f"http://127.0.0.1:{folder_port}/")
        b.wait("(document.getElementById('map').dataset.drawn || '').startsWith('20x20') && "
               "+document.getElementById('chart_rate').dataset.points > 0", 20,
               "the finished run's page")
        print(f"--run_dir: {rows} stats rows of epochs {sorted(epochs)}, the final greedy episode drawn")
    finally:
        b.close()
    print("PASS")


try:
    main()
finally:
    for p in reversed(started):
        if p.poll() is None:
            p.terminate()
    for p in started:
        try:
            p.wait(15)
        except subprocess.TimeoutExpired:
            p.kill()
    shutil.rmtree(tmp, ignore_errors=True)
