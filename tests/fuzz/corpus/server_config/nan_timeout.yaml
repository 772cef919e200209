model: m.imp
sites: [a]
sensors:
  - { type: rvc_tty, site: a, path: x }
timeouts: { degraded_ms: nan }
