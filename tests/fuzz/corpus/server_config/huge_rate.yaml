model: m.imp
sites: [a]
sensors:
  - { type: rvc_tty, site: a, path: x }
output: { rate_hz: 1e300 }
