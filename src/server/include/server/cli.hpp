// poseserver's command line, as a library function so that the shipped binary (real model loader) and
// test builds (fake estimators) share one main. Exit codes: 0 ok, 2 bad input or usage (invalid config
// or model: the message names the key or file), 1 internal error (e.g. a device layer failure at
// start-up that is not a config error).
#pragma once

#include <functional>
#include <string>

#include "sensors/source_factory.hpp"
#include "server/frame_estimator.hpp"

namespace imupose::server {

/// `source_factories`: the sensor input types the config may name (builtin_source_factories() plus
/// what the executable links, e.g. the HID input). `list_devices`: what `--list-devices` prints (e.g.
/// hidapi's enumeration, from the HID module, which the server library does not depend on); empty: the
/// option reports that this build has none.
int poseserver_main(int argc, char** argv, const EstimatorLoader& loader,
                    const sensors::SourceFactories& source_factories,
                    const std::function<std::string()>& list_devices = {});

}  // namespace imupose::server
