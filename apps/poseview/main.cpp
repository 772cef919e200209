// poseview: serves a live 3D view of poseserver's poses to a browser. See docs/poseview.md.
#include "viewer/cli.hpp"
#include "viewer/skeleton_figure.hpp"

int main(int argc, char** argv) {
  return imupose::viewer::poseview_main(argc, argv, imupose::viewer::make_skeleton_figure);
}
