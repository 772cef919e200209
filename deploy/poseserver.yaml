%YAML:1.0
---
# /etc/imupose/poseserver.yaml — the packaged default: replays the shipped demo sensor recording through
# the shipped demo model (no sensors needed) and publishes poses on this host only (ttl=0).
# For real sensors start from /usr/share/imupose/poseserver-rvc-example.yaml, then
#   poseserver --config /etc/imupose/poseserver.yaml --check-config && systemctl enable --now poseserver
# Reference of every key: /usr/share/doc/imupose/poseserver.md.
model: /usr/share/imupose/demo/demo.imp
sites: [left_wrist, right_wrist, left_shin, right_shin]
sensors:
  - type: replay
    sites: [left_wrist, right_wrist, left_shin, right_shin]
    path: /usr/share/imupose/demo/demo_sensors.csv
    speed: 1
    loop: 1
output: { trigger: master, master_site: left_wrist, rate_hz: 100, variance: 1 }
# ttl=0: poses (health data) stay on this machine. LCM has no authentication or encryption; read
# "Security and privacy" in poseserver.md before raising it.
lcm: { url: "udpm://239.255.76.67:7667?ttl=0" }
# Real-time scheduling after start-up (the unit grants LimitRTPRIO=20 and LimitMEMLOCK).
realtime: { policy: fifo, priority: 20, lock_memory: 1, huge_pages: 1 }
log_level: info
