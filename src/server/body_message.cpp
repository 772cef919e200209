#include "server/body_message.hpp"

#include <cstddef>
#include <string>

#include "imupose/core/error.hpp"

namespace imupose::server {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw FormatError("skeleton_t: " + what);
}

void expect_count(const std::string& field, std::size_t got, std::int32_t count) {
  if (count < 0 || got != static_cast<std::size_t>(count))
    fail(field + " has " + std::to_string(got) + " entries for a count of " + std::to_string(count));
}

}  // namespace

void set_body(imupose::skeleton_t& msg, const std::optional<BodySkeleton>& body) {
  msg.body_model.clear();
  msg.up_axis.clear();
  msg.segment_names.clear();
  msg.segment_parent.clear();
  msg.segment_offset.clear();
  msg.segment_rest_rotation.clear();
  msg.end_site_segment.clear();
  msg.end_site_offset.clear();
  msg.body_joint_names.clear();
  msg.body_joint_chains.clear();
  msg.body_joint_segment.clear();
  msg.body_joint_order.clear();
  msg.dof_joint.clear();
  msg.dof_component.clear();
  if (body) {
    msg.body_model = body->body_model;
    msg.up_axis = body->up_axis == UpAxis::kZ ? "Z" : "Y";
    for (std::size_t i = 0; i < body->segments.size(); ++i) {
      const BodySegment& s = body->segments[i];
      msg.segment_names.push_back(s.name);
      msg.segment_parent.push_back(s.parent);
      msg.segment_offset.push_back({s.offset.x(), s.offset.y(), s.offset.z()});
      const Eigen::Quaterniond& q = s.rest_rotation;
      msg.segment_rest_rotation.push_back({q.w(), q.x(), q.y(), q.z()});
      for (const Eigen::Vector3d& e : s.end_sites) {
        msg.end_site_segment.push_back(static_cast<std::int32_t>(i));
        msg.end_site_offset.push_back({e.x(), e.y(), e.z()});
      }
    }
    for (std::size_t k = 0; k < body->joints.size(); ++k) {
      const BodySkeletonJoint& j = body->joints[k];
      msg.body_joint_names.push_back(j.name);
      msg.body_joint_chains.emplace_back(chain_name(j.chain));
      msg.body_joint_segment.push_back(j.segment);
      msg.body_joint_order.push_back(j.order.to_string());
      for (const BodyDof& d : j.dofs) {
        msg.dof_joint.push_back(static_cast<std::int32_t>(k));
        msg.dof_component.push_back(static_cast<std::int8_t>(d.component));
      }
    }
  }
  msg.num_segments = static_cast<std::int32_t>(msg.segment_names.size());
  msg.num_end_sites = static_cast<std::int32_t>(msg.end_site_segment.size());
  msg.num_body_joints = static_cast<std::int32_t>(msg.body_joint_names.size());
  msg.num_dofs = static_cast<std::int32_t>(msg.dof_joint.size());
}

std::optional<BodySkeleton> body_from_message(const imupose::skeleton_t& msg) {
  if (msg.num_segments == 0) return std::nullopt;
  expect_count("segment_names", msg.segment_names.size(), msg.num_segments);
  expect_count("segment_parent", msg.segment_parent.size(), msg.num_segments);
  expect_count("segment_offset", msg.segment_offset.size(), msg.num_segments);
  expect_count("segment_rest_rotation", msg.segment_rest_rotation.size(), msg.num_segments);
  expect_count("end_site_segment", msg.end_site_segment.size(), msg.num_end_sites);
  expect_count("end_site_offset", msg.end_site_offset.size(), msg.num_end_sites);
  expect_count("body_joint_names", msg.body_joint_names.size(), msg.num_body_joints);
  expect_count("body_joint_chains", msg.body_joint_chains.size(), msg.num_body_joints);
  expect_count("body_joint_segment", msg.body_joint_segment.size(), msg.num_body_joints);
  expect_count("body_joint_order", msg.body_joint_order.size(), msg.num_body_joints);
  expect_count("dof_joint", msg.dof_joint.size(), msg.num_dofs);
  expect_count("dof_component", msg.dof_component.size(), msg.num_dofs);
  if (msg.num_joints != msg.num_dofs)
    fail("num_dofs " + std::to_string(msg.num_dofs) + " differs from num_joints " +
         std::to_string(msg.num_joints));
  if (msg.up_axis != "Y" && msg.up_axis != "Z") fail("up_axis '" + msg.up_axis + "'; expected Y or Z");

  BodySkeleton body;
  body.body_model = msg.body_model;
  body.up_axis = msg.up_axis == "Z" ? UpAxis::kZ : UpAxis::kY;
  for (std::size_t i = 0; i < msg.segment_names.size(); ++i) {
    BodySegment s;
    s.name = msg.segment_names[i];
    s.parent = msg.segment_parent[i];
    const auto& o = msg.segment_offset[i];
    s.offset = Eigen::Vector3d(o[0], o[1], o[2]);
    const auto& q = msg.segment_rest_rotation[i];
    s.rest_rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    body.segments.push_back(std::move(s));
  }
  for (std::size_t e = 0; e < msg.end_site_segment.size(); ++e) {
    const std::int32_t seg = msg.end_site_segment[e];
    if (seg < 0 || seg >= msg.num_segments)
      fail("end site " + std::to_string(e) + " on segment " + std::to_string(seg) + ", out of range");
    const auto& o = msg.end_site_offset[e];
    body.segments[static_cast<std::size_t>(seg)].end_sites.emplace_back(o[0], o[1], o[2]);
  }
  for (std::size_t k = 0; k < msg.body_joint_names.size(); ++k) {
    BodySkeletonJoint j;
    j.name = msg.body_joint_names[k];
    const std::optional<Chain> chain = parse_chain(msg.body_joint_chains[k]);
    if (!chain) fail("body joint '" + j.name + "': unknown chain '" + msg.body_joint_chains[k] + "'");
    j.chain = *chain;
    j.segment = msg.body_joint_segment[k];
    try {
      j.order = parse_euler_order(msg.body_joint_order[k]);
    } catch (const Error& e) {
      fail("body joint '" + j.name + "': " + e.what());
    }
    body.joints.push_back(std::move(j));
  }
  for (std::size_t i = 0; i < msg.dof_joint.size(); ++i) {
    const std::int32_t k = msg.dof_joint[i];
    if (k < 0 || k >= msg.num_body_joints)
      fail("dof " + std::to_string(i) + " on body joint " + std::to_string(k) + ", out of range");
    // The angle vector lists a joint's dofs together, joints in order.
    if (i > 0 && k < msg.dof_joint[i - 1]) fail("dof " + std::to_string(i) + ": body joints out of order");
    const std::string name = i < msg.joint_names.size() ? msg.joint_names[i] : "dof" + std::to_string(i);
    body.joints[static_cast<std::size_t>(k)].dofs.push_back({name, msg.dof_component[i]});
  }
  const std::vector<std::string> problems = body.problems();
  if (!problems.empty()) {
    std::string m = "invalid body:";
    for (const std::string& p : problems) m += " " + p + ";";
    fail(m);
  }
  return body;
}

}  // namespace imupose::server
