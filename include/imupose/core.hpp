// imupose/core: errors, angles, orientations, feature standardisation.
#pragma once

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"
#include "imupose/core/standardizer.hpp"
