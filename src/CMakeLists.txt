# The compiled support library for the apps, one static library per area (each folder owns its
# CMakeLists.txt): io/ (CSV, YAML via OpenCV FileStorage), sensors/ (transports), server/ (frames,
# pipeline, LCM), report/ (plots). Nothing here leaks into include/imupose.
imupose_add_subdirectories()
