%YAML:1.0
---
model: m.imp
sites: [a]
sensors:
  - { type: rvc_tty, site: a, path: pty }
