model: model.imp
sites: [a, b]
sensors:
  - { type: replay, sites: [a, b], path: log.csv, speed: 0 }
output: { trigger: master, master_site: a }
lcm: { url: "memq://" }
timeouts: { degraded_ms: 15, hold_ms: 100 }
on_replay_end: keep_running
