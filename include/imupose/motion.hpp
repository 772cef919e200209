// imupose/motion: motion capture and sensors in the body: BVH, body model, kinematics, cleanup, virtual
// sensors, noise, features, time alignment, pose error, the body skeleton (angles -> joint positions).
#pragma once

#include "imupose/motion/body_model.hpp"
#include "imupose/motion/body_skeleton.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"
#include "imupose/motion/motion_cleanup.hpp"
#include "imupose/motion/pose_error.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/sensor_noise.hpp"
#include "imupose/motion/time_alignment.hpp"
#include "imupose/motion/virtual_sensor.hpp"
