# A Prometheus scrape configuration for mndq_dashboard's /metrics (docs/dashboard.md):
#   build/bin/mndq_dashboard --run_id=r1 --port=8080 &
#   prometheus --config.file=deploy/prometheus.yml --web.listen-address=127.0.0.1:9090
# One dashboard per run; add a target per run (each on its own --port).
global:
  scrape_interval: 5s
scrape_configs:
  - job_name: mndq
    static_configs:
      - targets: ['127.0.0.1:8080']
