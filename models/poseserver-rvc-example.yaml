%YAML:1.0
---
# poseserver with four BNO08x sensors in UART-RVC mode (115200 8N1, 100 Hz) on USB-serial adapters,
# selected by the adapters' USB serial numbers (stable across replugs; `poseserver --list-serial-ports`
# prints them). Reference of every key: docs/poseserver.md. Relative paths are relative to this file,
# here and installed alike (/usr/share/imupose/ holds demo/ as models/ does).
# Change this line to your person's model (posetrain --out alice.imp); the demo model only shows the way.
model: demo/demo.imp
sites: [left_wrist, right_wrist, left_shin, right_shin]
sensors:
  - { type: rvc_serial, site: left_wrist,  usb_serial: "A10K1ABC" }
  - { type: rvc_serial, site: right_wrist, usb_serial: "A10K1ABD" }
  - { type: rvc_serial, site: left_shin,   usb_serial: "A10K1ABE" }
  # Without libserialport (or for a pty/FIFO): plain termios on any path.
  - { type: rvc_tty,    site: right_shin,  path: /dev/imupose/right_shin, baud: 115200 }
output: { trigger: rate, rate_hz: 100, variance: 1 }
# Lowest wake-up latency (no CPU idles in a state slower than 0 µs to leave), at the price of power;
# needs the udev rule in deploy/99-imupose.rules. See "Latency" in docs/poseserver.md.
# latency: { cpu_dma_latency_us: 0 }
# ttl=0: poses (health data) stay on this host; LCM has no authentication or encryption. To watch them
# from another machine see "Security and privacy" in docs/poseserver.md (--check-config warns on ttl >= 1).
lcm: { url: "udpm://239.255.76.67:7667?ttl=0" }
# Real-time scheduling and locked memory after start-up: keeps the packet -> publish latency low when
# recorders or viewers keep the CPUs busy. The systemd unit grants it (LimitRTPRIO=, LimitMEMLOCK=).
realtime: { policy: fifo, priority: 20, lock_memory: 1, huge_pages: 1 }
timeouts: { degraded_ms: 50, hold_ms: 500, reconnect_min_ms: 100, reconnect_max_ms: 5000 }
calibration:
  on_start: 0
  duration_s: 3
  # The unit's state directory (StateDirectory=imupose); change it when running outside the unit.
  file: /var/lib/imupose/calibration.yaml
  # What each sensor reads in the reference pose (degrees; yaw ignored), e.g. arms hanging, standing.
  reference: { left_wrist: [0, 90, 0], right_wrist: [0, 90, 0], left_shin: [0, 90, 0], right_shin: [0, 90, 0] }
