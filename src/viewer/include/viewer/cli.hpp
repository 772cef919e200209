// poseview's command line as a library function (apps/poseview/main.cpp stays thin and tests can
// run it). Exit codes: 0 ok, 2 usage error or unreadable log, 1 internal error (e.g. the port is taken).
#pragma once

#include "viewer/message_router.hpp"

namespace imupose::viewer {

int poseview_main(int argc, char** argv, const FigureFactory& figures);

}  // namespace imupose::viewer
