# One folder per tool (apps/<tool>/main.cpp): thin, parse the command line and call the libraries.
add_subdirectory(posedemo_model)
add_subdirectory(poseeval)
add_subdirectory(poseexport)
add_subdirectory(posepredict)
add_subdirectory(poseserver)
add_subdirectory(posesub)
add_subdirectory(posesynth)
add_subdirectory(posetrain)
