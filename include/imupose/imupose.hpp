// The whole header library (Eigen only). Prefer the domain headers (imupose/learn.hpp, ...) or single
// headers: the real-time path needs only imupose/learn/estimator.hpp and imupose/model/model_file.hpp.
#pragma once

#include "imupose/core.hpp"
#include "imupose/learn.hpp"
#include "imupose/model.hpp"
#include "imupose/motion.hpp"
#include "imupose/sensors.hpp"
