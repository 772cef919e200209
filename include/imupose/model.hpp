// imupose/model: the trained model and its binary file (every section codec).
#pragma once

#include "imupose/model/model.hpp"
#include "imupose/model/model_file.hpp"
