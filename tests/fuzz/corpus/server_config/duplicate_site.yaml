model: m.imp
sites: [a, a]
sensors:
  - { type: rvc_tty, site: a, path: x }
