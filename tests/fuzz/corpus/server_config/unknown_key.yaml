model: m.imp
sites: [a]
sensors:
  - { type: rvc_tty, site: a, path: x }
onreplay_end: exit
