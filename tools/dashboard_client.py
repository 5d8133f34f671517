#!/usr/bin/env python3
"""A client of mndq_dashboard as a page or a scraper is, for tools/throughput.sh --dashboard:
one process (not a curl per request, whose start-up alone costs a few percent of a 2-core
machine) that reads the page's state and /metrics, both every 0.5 s, until it is killed.

  /usr/bin/python3 tools/dashboard_client.py http://127.0.0.1:PORT/
"""
import sys
import time
import urllib.request


def main():
    if len(sys.argv) != 2 or not sys.argv[1].startswith("http://"):
        sys.exit("usage: dashboard_client.py http://HOST:PORT/")
    base = sys.argv[1] if sys.argv[1].endswith("/") else sys.argv[1] + "/"
    while True:
        for path in ("api/state", "metrics"):
            urllib.request.urlopen(base + path, timeout=5).read()
        time.sleep(0.5)


if __name__ == "__main__":
    main()
