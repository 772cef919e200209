#include "viewer/snapshot_json.hpp"

#include <nlohmann/json.hpp>

namespace imupose::viewer {

namespace {

std::string class_name(const Snapshot& s, int c) {
  if (c >= 0 && static_cast<std::size_t>(c) < s.activity_names.size())
    return s.activity_names[static_cast<std::size_t>(c)];
  return c < 0 ? std::string() : "class " + std::to_string(c);
}

nlohmann::json status_flags(std::int32_t status) {
  nlohmann::json flags = nlohmann::json::array();
  if (status & imupose::pose_t::STATUS_DEGRADED) flags.push_back("degraded");
  if (status & imupose::pose_t::STATUS_CALIBRATING) flags.push_back("calibrating");
  if (status & imupose::pose_t::STATUS_UNCALIBRATED) flags.push_back("uncalibrated");
  if (status & imupose::pose_t::STATUS_HELD) flags.push_back("held");
  return flags;
}

}  // namespace

std::string snapshot_json(const Snapshot& s) {
  nlohmann::json j;
  j["model_id"] = s.model_id;
  j["has_pose"] = s.has_pose;
  j["seq"] = s.seq;
  j["utime"] = s.utime;
  j["pose_age_s"] = s.pose_age_s;
  j["status"] = status_flags(s.status);
  j["latency_us"] = s.latency_us;
  j["pose_rate_hz"] = s.pose_rate_hz;
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < s.point_names.size(); ++i) {
    nlohmann::json p;
    p["name"] = s.point_names[i];
    p["parent"] = i < s.point_parents.size() ? s.point_parents[i] : -1;
    if (i < s.points.size()) p["p"] = {s.points[i].x(), s.points[i].y(), s.points[i].z()};
    if (i < s.point_sigma_m.size()) p["sigma_m"] = s.point_sigma_m[i];
    points.push_back(std::move(p));
  }
  j["points"] = std::move(points);
  nlohmann::json acts = nlohmann::json::array();
  for (std::size_t a = 0; a < std::max(s.activity_names.size(), s.activity_weights.size()); ++a) {
    acts.push_back({{"name", class_name(s, static_cast<int>(a))},
                    {"weight", a < s.activity_weights.size() ? s.activity_weights[a] : 0.0}});
  }
  j["activities"] = std::move(acts);
  j["frame_class"] = class_name(s, s.frame_class);
  j["window_class"] = class_name(s, s.window_class);
  nlohmann::json sites = nlohmann::json::array();
  for (std::size_t k = 0; k < s.site_names.size(); ++k) {
    nlohmann::json site = {
        {"name", s.site_names[k]},
        {"state",
         std::string(site_state_name(k < s.site_states.size() ? s.site_states[k] : SiteState::kMissing))}};
    if (k < s.site_age_s.size() && s.site_age_s[k] >= 0) site["age_s"] = s.site_age_s[k];
    sites.push_back(std::move(site));
  }
  j["sites"] = std::move(sites);
  j["problem"] = s.problem;
  j["source"] = {{"kind", s.source.kind},
                 {"name", s.source.name},
                 {"paused", s.source.paused},
                 {"ended", s.source.ended},
                 {"position_s", s.source.position_s},
                 {"duration_s", s.source.duration_s}};
  return j.dump();
}

}  // namespace imupose::viewer
