// One decoding path for both sources (live subscription and log player): a message's bytes and its
// channel in, the view model updated. Bytes that do not decode as the channel's type are counted,
// never thrown: a recording or a network may carry anything.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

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

class MessageRouter {
 public:
  MessageRouter(ViewModel& model, ViewerChannels channels, FigureFactory figures)
      : model_(model), channels_(std::move(channels)), figures_(std::move(figures)) {}

  void route(const std::string& channel, const void* data, int size, std::int64_t received_us);

  [[nodiscard]] const ViewerChannels& channels() const noexcept { return channels_; }
  [[nodiscard]] std::int64_t undecodable() const noexcept { return undecodable_; }

 private:
  ViewModel& model_;
  ViewerChannels channels_;
  FigureFactory figures_;
  std::string figure_for_;  ///< the skeleton message the current figure was built from (encoded)
  std::int64_t undecodable_ = 0;
};

}  // namespace imupose::viewer
