%YAML:1.0
---
# poseserver demo: replays the shipped demo sensor log through the shipped demo model and publishes
# poses on LCM. Run (inside a private network namespace here, see README / scripts/netns-run):
#   scripts/netns-run sh -c 'build-test/apps/poseserver/poseserver --config models/poseserver-demo.yaml &
#                            build-test/apps/posesub/posesub --count 200'
# Relative paths are relative to this file. Reference of every key: docs/poseserver.md.
model: demo/demo.imp
# Body sites in the model's input order (the model file records them; a mismatch is a config error).
sites: [left_wrist, right_wrist, left_shin, right_shin]
sensors:
  # The raw sensor log (utime,site,yaw_rad,pitch_rad,roll_rad) written by posesynth, replayed at recorded
  # speed and looped. speed: 2 plays twice as fast; speed: 0 as fast as possible (use trigger: master).
  - type: replay
    sites: [left_wrist, right_wrist, left_shin, right_shin]
    path: demo/demo_sensors.csv
    speed: 1
    loop: 1
output:
  trigger: master
  master_site: left_wrist
  rate_hz: 100
  variance: 1
lcm:
  url: "udpm://239.255.76.67:7667?ttl=0"
  pose_channel: IMUPOSE_POSE
  sensor_channel: IMUPOSE_SENSORS
  status_channel: IMUPOSE_STATUS
  skeleton_channel: IMUPOSE_SKELETON
  calibrate_channel: IMUPOSE_CALIBRATE
timeouts:
  degraded_ms: 50
  hold_ms: 500
log_level: info
