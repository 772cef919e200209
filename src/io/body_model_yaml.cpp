#include "io/body_model_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "io/csv_table.hpp"
#include "io/yaml_reader.hpp"

// Set by src/io/CMakeLists.txt; the fallbacks keep the file compilable on its own.
#ifndef IMUPOSE_SOURCE_BODY_MODEL_DIR
#define IMUPOSE_SOURCE_BODY_MODEL_DIR "models/body"
#endif
#ifndef IMUPOSE_INSTALLED_BODY_MODEL_DIR
#define IMUPOSE_INSTALLED_BODY_MODEL_DIR "/usr/local/share/imupose/body"
#endif
#ifndef IMUPOSE_BODY_MODEL_DIR_FROM_BINDIR
#define IMUPOSE_BODY_MODEL_DIR_FROM_BINDIR "../share/imupose/body"
#endif

namespace imupose::io {
namespace {

using Need = YamlReader::Need;

std::string idx(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

std::optional<EulerOrder> euler_order(YamlReader& r, const YamlNode& n, const std::string& key) {
  const auto text = r.string(n, key, Need::kRequired);
  if (!text) return std::nullopt;
  try {
    return parse_euler_order(*text);
  } catch (const InvalidArgument& e) {
    r.problem(key, e.what());
    return std::nullopt;
  }
}

ReferenceRotation reference_rotation(YamlReader& r, const YamlNode& e, const std::string& key) {
  ReferenceRotation rr;
  if (e.is_map()) r.check_keys(e, key, {"joint", "wxyz", "order", "degrees"});
  rr.joint = r.string(e["joint"], key + ".joint", Need::kRequired).value_or("");
  if (!e["wxyz"].is_none()) {
    if (const auto v = r.numbers(e["wxyz"], key + ".wxyz", 4)) {
      const Eigen::Quaterniond q((*v)[0], (*v)[1], (*v)[2], (*v)[3]);
      if (std::abs(q.norm() - 1.0) > 1e-3)
        r.problem(key + ".wxyz",
                  "quaternion norm " + std::to_string(q.norm()) + ", expected a unit quaternion");
      rr.rotation = q.normalized();
    }
  } else if (!e["degrees"].is_none()) {
    const auto order = euler_order(r, e["order"], key + ".order");
    const auto v = order ? r.numbers(e["degrees"], key + ".degrees", 3) : std::nullopt;
    if (order && v)
      rr.rotation = euler_to_quaternion(Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]) * kRadPerDeg, *order);
  } else {
    r.problem(key, "expected 'wxyz: [w, x, y, z]' or 'order' + 'degrees: [a, b, c]'");
  }
  return rr;
}

BodyJoint body_joint(YamlReader& r, const YamlNode& j, const std::string& key) {
  BodyJoint bj;
  if (j.is_map()) r.check_keys(j, key, {"name", "chain", "skeleton", "order", "dofs"});
  bj.name = r.string(j["name"], key + ".name", Need::kRequired).value_or("");
  if (const auto chain = r.string(j["chain"], key + ".chain", Need::kRequired)) {
    if (const auto c = parse_chain(*chain)) {
      bj.chain = *c;
    } else {
      r.problem(key + ".chain",
                "'" + *chain + "', expected torso, left_arm, right_arm, left_leg or right_leg");
    }
  }
  const YamlNode sk = j["skeleton"];
  if (sk.is_string()) {
    bj.skeleton_joints.push_back(sk.as_string());
  } else if (sk.is_seq() && sk.size() > 0) {
    for (std::size_t k = 0; k < sk.size(); ++k)
      if (const auto s = r.string(sk[k], idx(key + ".skeleton", k), Need::kRequired))
        bj.skeleton_joints.push_back(*s);
  } else {
    r.problem(key + ".skeleton",
              "found " + sk.kind() + ", expected a skeleton joint name or a sequence of them (parent first)");
  }
  if (const auto order = euler_order(r, j["order"], key + ".order")) bj.order = *order;
  const YamlNode dofs = j["dofs"];
  if (!dofs.is_seq() || dofs.size() == 0) {
    r.problem(key + ".dofs",
              "found " + dofs.kind() + ", expected a non-empty sequence of { name, component }");
    return bj;
  }
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    const std::string dk = idx(key + ".dofs", k);
    BodyDof d;
    if (dofs[k].is_map()) r.check_keys(dofs[k], dk, {"name", "component"});
    d.name = r.string(dofs[k]["name"], dk + ".name", Need::kRequired).value_or("");
    if (const auto c = r.integer(dofs[k]["component"], dk + ".component", Need::kRequired)) {
      d.component = *c;
      if (d.component < 0 || d.component > 2)
        r.problem(dk + ".component",
                  "value " + std::to_string(d.component) + " out of range, expected 0, 1 or 2");
    }
    bj.dofs.push_back(d);
  }
  return bj;
}

BodyModel parse(const YamlNode& root, const std::string& source) {
  YamlReader r("body model " + source, YamlReader::Mode::kCollect);
  BodyModel m;
  if (root.is_map())
    r.check_keys(root, "", {"name", "description", "length_scale", "up_axis", "reference_pose", "joints"});
  m.name = r.string(root["name"], "name", Need::kRequired).value_or("");
  m.description = r.string(root["description"], "description").value_or("");
  if (const auto scale = r.number(root["length_scale"], "length_scale", Need::kRequired)) {
    m.length_scale = *scale;
    if (!(m.length_scale > 0.0))
      r.problem("length_scale",
                "value " + format_double(m.length_scale) + " out of range, expected metres per BVH unit > 0");
  }
  const std::string up = r.string(root["up_axis"], "up_axis").value_or("Y");
  if (up == "Y" || up == "y") {
    m.up_axis = UpAxis::kY;
  } else if (up == "Z" || up == "z") {
    m.up_axis = UpAxis::kZ;
  } else {
    r.problem("up_axis", "'" + up + "', expected Y or Z");
  }

  const YamlNode ref = root["reference_pose"];
  if (!ref.is_none()) {
    if (!ref.is_seq()) {
      r.problem(
          "reference_pose",
          "found " + ref.kind() + ", expected a sequence of { joint, wxyz } or { joint, order, degrees }");
    } else {
      for (std::size_t i = 0; i < ref.size(); ++i)
        m.reference_pose.push_back(reference_rotation(r, ref[i], idx("reference_pose", i)));
    }
  }

  const YamlNode joints = root["joints"];
  if (!joints.is_seq() || joints.size() == 0) {
    r.problem("joints", "found " + joints.kind() + ", expected a non-empty sequence of anatomical joints");
  } else {
    for (std::size_t i = 0; i < joints.size(); ++i)
      m.joints.push_back(body_joint(r, joints[i], idx("joints", i)));
  }
  // The model's own consistency checks (35 dofs, ...) only mean something for a well-formed file.
  if (r.problems().empty())
    for (const std::string& p : m.problems()) r.add_problem(p);
  r.throw_if_problems();
  return m;
}

}  // namespace

BodyModel parse_body_model(const std::string& yaml_text, const std::string& source) {
  return parse(YamlDocument::parse_text(yaml_text, source).root(), source);
}

BodyModel load_body_model(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open body model for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_body_model(ss.str(), path.string());
}

std::vector<std::filesystem::path> body_model_dir_candidates() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("IMUPOSE_BODY_MODEL_DIR"); env && *env) dirs.emplace_back(env);
  dirs.emplace_back(IMUPOSE_SOURCE_BODY_MODEL_DIR);
  dirs.emplace_back(IMUPOSE_INSTALLED_BODY_MODEL_DIR);
  // Linux: the executable's own path; elsewhere (or in a sandbox without /proc) just skipped.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path()) {
    dirs.push_back((exe.parent_path() / IMUPOSE_BODY_MODEL_DIR_FROM_BINDIR).lexically_normal());
  }
  return dirs;
}

std::filesystem::path default_body_model_dir() {
  if (const char* env = std::getenv("IMUPOSE_BODY_MODEL_DIR"); env && *env) return env;
  for (const auto& dir : body_model_dir_candidates()) {
    std::error_code ec;
    if (std::filesystem::is_directory(dir, ec)) return dir;
  }
  return IMUPOSE_INSTALLED_BODY_MODEL_DIR;
}

std::optional<BodyModelMatch> detect_body_model(const Skeleton& skeleton, const std::filesystem::path& dir,
                                                std::vector<std::string>* problems) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  if (ec && problems) problems->push_back(dir.string() + ": cannot list body models: " + ec.message());
  std::sort(files.begin(), files.end());
  std::optional<BodyModelMatch> best;
  std::size_t best_names = 0;
  for (const auto& f : files) {
    try {
      BodyModel m = load_body_model(f);
      const std::size_t names = m.skeleton_joint_names().size();
      if (m.fits(skeleton) && (!best || names > best_names)) {
        best_names = names;
        best = BodyModelMatch{f, std::move(m)};
      }
    } catch (const Error& e) {
      if (problems) problems->push_back(e.what());
    }
  }
  return best;
}

}  // namespace imupose::io
