# One folder per tool (apps/<tool>/main.cpp + CMakeLists.txt): thin, parse the CLI and call the libraries.
imupose_add_subdirectories()
