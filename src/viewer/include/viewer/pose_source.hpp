// Where the viewer's messages come from: a live LCM subscription or an lcm-logger file. Each runs
// its own thread and feeds a MessageRouter; the HTTP side asks it for its clock, its state and, for
// a log, to pause or seek.
#pragma once

#include <cstdint>
#include <string>

#include "viewer/view_model.hpp"

namespace imupose::viewer {

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  /// The clock of the receive times the source hands the router (µs).
  [[nodiscard]] virtual std::int64_t now_us() const = 0;
  [[nodiscard]] virtual SourceInfo info() const = 0;
  /// Player controls; a live source has none: false with `error` set.
  virtual bool set_paused(bool paused, std::string& error) = 0;
  virtual bool seek(double position_s, std::string& error) = 0;
};

}  // namespace imupose::viewer
