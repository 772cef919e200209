model: m.imp
sites: [a]
sensors:
  - { type: rvc_tty, site: a, path: x }
calibration: { reference: { a: [0, 1e9, 0] } }
