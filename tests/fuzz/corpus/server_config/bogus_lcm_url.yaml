model: m.imp
sites: [a]
sensors:
  - { type: rvc_tty, site: a, path: x }
lcm: { url: "bogus://x" }
