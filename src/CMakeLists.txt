# The support libraries of the tools, one per pipeline stage, bottom layer first (docs/architecture.md).
# Each links only the layers below it and exports only its own include root.
#   io       file formats: CSV, YAML (OpenCV FileStorage), sensor logs, atomic files and output sets
#   cli      the tools' command lines: ranged numeric options, progress, errors → exit codes  (io)
#   report   SVG plots, markdown tables
#   dataset  recordings + manifest -> per-actor X, Y                       (io)
#   train    person trainer and the training back end                      (dataset, io)
#   eval     the paper's experiments and their report                      (train, dataset, report, io)
#   sensors  transports and sensor sources                                 (io)
#   hid      HID input: HID Sensor devices and the body hub               (sensors)
#   server   poseserver's loop, config, frames, calibration, LCM           (sensors, io)
#   viewer   poseview: view model, LCM and log sources, HTTP page server     (server)
add_subdirectory(io)
add_subdirectory(cli)
add_subdirectory(report)
add_subdirectory(dataset)
add_subdirectory(train)
add_subdirectory(eval)
add_subdirectory(sensors)
add_subdirectory(sensors/hid)
add_subdirectory(server)
add_subdirectory(viewer)
