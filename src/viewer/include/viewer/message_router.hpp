// One decoding path for both sources (live subscription and log player): a message's bytes and its
// channel in, the view model updated. Bytes that do not decode as the channel's type are counted and
// skipped, never thrown: a recording or a network may carry anything, e.g. a status_t of an older
// poseserver (whose fingerprint differs). The first such message of each channel is reported once.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "imupose/skeleton_t.hpp"
#include "viewer/figure_model.hpp"
#include "viewer/view_model.hpp"

namespace imupose::viewer {

struct ViewerChannels {
  std::string pose = "IMUPOSE_POSE";
  std::string sensors = "IMUPOSE_SENSORS";
  std::string status = "IMUPOSE_STATUS";
  std::string skeleton = "IMUPOSE_SKELETON";
};

/// Builds the figure of a skeleton message; null with `problem` set when it cannot be drawn.
using FigureFactory =
    std::function<std::shared_ptr<const FigureModel>(const imupose::skeleton_t& msg, std::string& problem)>;

/// Receives the one-line warnings of the router (default: standard error).
using WarningSink = std::function<void(const std::string& line)>;

/// Writes `line` to standard error.
void warn_on_stderr(const std::string& line);

class MessageRouter {
 public:
  MessageRouter(ViewModel& model, ViewerChannels channels, FigureFactory figures,
                WarningSink warn = warn_on_stderr)
      : model_(model), channels_(std::move(channels)), figures_(std::move(figures)), warn_(std::move(warn)) {}

  void route(const std::string& channel, const void* data, int size, std::int64_t received_us);

  [[nodiscard]] const ViewerChannels& channels() const noexcept { return channels_; }
  [[nodiscard]] std::int64_t undecodable() const noexcept { return undecodable_; }

 private:
  /// Counts a message that did not decode as `type`; warns on the first of its channel.
  void skip(const std::string& channel, const char* type);

  ViewModel& model_;
  ViewerChannels channels_;
  FigureFactory figures_;
  WarningSink warn_;
  std::vector<std::string> warned_channels_;
  std::string figure_for_;  ///< the skeleton message the current figure was built from (encoded)
  std::int64_t undecodable_ = 0;
};

}  // namespace imupose::viewer
