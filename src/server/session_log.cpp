#include "server/session_log.hpp"

#include <algorithm>

#include <lcm/lcm-cpp.hpp>

#include "imupose/core/error.hpp"
#include "imupose/pose_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "server/body_message.hpp"

namespace imupose::server {

double SessionLog::median_frame_time() const {
  if (utime.size() < 2) return 0.0;
  std::vector<std::int64_t> d;
  for (std::size_t i = 1; i < utime.size(); ++i) d.push_back(utime[i] - utime[i - 1]);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return static_cast<double>(d[d.size() / 2]) * 1e-6;
}

SessionLog read_session_log(const std::string& path, const std::string& pose_channel,
                            const std::string& skeleton_channel) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw Error("cannot open LCM log '" + path + "'");
  SessionLog out;
  bool have_skeleton = false;
  std::vector<Eigen::VectorXd> poses;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const std::string where = path + ": event " + std::to_string(e->eventnum) + " on " + e->channel;
    if (e->channel == skeleton_channel) {
      imupose::skeleton_t m;
      if (m.decode(e->data, 0, e->datalen) < 0) throw FormatError(where + ": not a skeleton_t");
      if (have_skeleton && m.model_id != out.model_id)
        throw FormatError(where + ": the model changes from '" + out.model_id + "' to '" + m.model_id +
                          "'; export the parts of one model separately");
      if (!have_skeleton) {
        out.model_id = m.model_id;
        out.joint_names = m.joint_names;
        out.activity_names = m.activity_names;
        have_skeleton = true;
      }
      if (!out.body) {
        try {
          out.body = body_from_message(m);
        } catch (const FormatError& err) {
          throw FormatError(where + ": " + err.what());
        }
      }
    } else if (e->channel == pose_channel) {
      imupose::pose_t p;
      if (p.decode(e->data, 0, e->datalen) < 0) throw FormatError(where + ": not a pose_t");
      out.utime.push_back(p.utime);
      out.seq.push_back(p.seq);
      out.window_class.push_back(p.window_class);
      poses.push_back(Eigen::Map<const Eigen::VectorXd>(p.joint_angles.data(),
                                                        static_cast<Eigen::Index>(p.joint_angles.size())));
    }
  }
  if (!have_skeleton) throw FormatError(path + ": no skeleton_t on " + skeleton_channel);
  const auto joints = static_cast<Eigen::Index>(out.joint_names.size());
  out.angles.resize(static_cast<Eigen::Index>(poses.size()), joints);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (poses[i].size() != joints)
      throw FormatError(path + ": pose " + std::to_string(i) + " (seq " + std::to_string(out.seq[i]) +
                        ") has " + std::to_string(poses[i].size()) + " joint angles; the skeleton names " +
                        std::to_string(joints));
    out.angles.row(static_cast<Eigen::Index>(i)) = poses[i].transpose();
  }
  return out;
}

}  // namespace imupose::server
