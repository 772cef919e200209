#include "server/cli.hpp"

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "imupose/core/error.hpp"
#include "io/message_text.hpp"
#include "sensors/serial_port_stream.hpp"
#include "server/lcm_reach.hpp"
#include "server/server.hpp"

namespace imupose::server {

int poseserver_main(int argc, char** argv, const EstimatorLoader& loader,
                    const sensors::SourceFactories& source_factories,
                    const std::function<std::string()>& list_devices) {
  // Before anything can start a thread: the signals go to the loop's signalfd only.
  block_server_signals();
  CLI::App app{
      "poseserver: reads body-worn orientation sensors, estimates the full-body pose (GP regression per "
      "activity, SVM activity window) and publishes it on LCM (imupose.pose_t). Signals: SIGINT/SIGTERM "
      "stop, "
      "SIGHUP reloads config and model, SIGUSR1 starts a mounting calibration."};
  std::string config;
  bool check = false;
  bool list_ports = false;
  bool list_devs = false;
  std::string lcm_url;
  app.add_option("-c,--config", config, "YAML config file (see docs/poseserver.md)");
  app.add_flag("--check-config", check,
               "validate the config and the model without opening devices, then exit");
  app.add_flag("--list-serial-ports", list_ports,
               "print the serial ports libserialport sees (name, USB serial) and exit");
  app.add_flag("--list-devices", list_devs,
               "print the HID devices hidapi enumerates, with config selectors, and exit");
  app.add_option("--lcm-url", lcm_url, "override lcm.url from the config");
  app.set_version_flag("--version", std::string("poseserver ") + IMUPOSE_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (list_ports) {
    for (const auto& p : sensors::list_serial_ports()) {
      std::printf("%s\t%s", p.name.c_str(), p.description.c_str());
      if (!p.usb_serial.empty())
        std::printf("\tusb_serial=%s\tvid=%04x\tpid=%04x", p.usb_serial.c_str(), p.usb_vid, p.usb_pid);
      std::printf("\n");
    }
    return 0;
  }
  if (list_devs) {
    if (!list_devices) {
      std::cerr << "poseserver: this build has no HID input\n";
      return 2;
    }
    std::cout << list_devices();
    return 0;
  }
  if (config.empty()) {
    std::cerr << "poseserver: --config FILE is required (see --help)\n";
    return 2;
  }
  if (check) {
    try {
      const ServerConfig c = check_server_config(config, loader, source_factories);
      std::printf("%s: ok (%zu sites, %zu sensor inputs, model %s)\n", config.c_str(), c.sites.size(),
                  c.sensors.size(), c.model_path.c_str());
      const std::string reach = lcm_reach_warning(lcm_url.empty() ? c.lcm.url : lcm_url);
      if (!reach.empty()) std::cerr << "poseserver: warning: " << config << ": " << reach << "\n";
      return 0;
    } catch (const FormatError& e) {
      std::cerr << "poseserver: invalid: " << io::printable_message(e.what()) << "\n";
      return 2;
    } catch (const InvalidArgument& e) {
      std::cerr << "poseserver: invalid: " << io::printable_message(e.what()) << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "poseserver: " << io::printable_message(e.what()) << "\n";
      return 1;
    }
  }
  try {
    ServerOptions opt;
    opt.loader = loader;
    opt.source_factories = source_factories;
    opt.lcm_url_override = lcm_url;
    Server server(config, std::move(opt));
    spdlog::get("poseserver")->set_level(spdlog::level::from_str(server.config().log_level));
    return server.run();
  } catch (const FormatError& e) {
    std::cerr << "poseserver: invalid: " << io::printable_message(e.what()) << "\n";
    return 2;
  } catch (const InvalidArgument& e) {
    std::cerr << "poseserver: invalid: " << io::printable_message(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "poseserver: " << io::printable_message(e.what()) << "\n";
    return 1;
  }
}

}  // namespace imupose::server
