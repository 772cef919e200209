#include "io/body_model_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include <opencv2/core.hpp>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"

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

// Collects every problem of a file, so one run reports them all.
struct Reader {
  std::string source;
  std::vector<std::string> errors;

  void error(const std::string& key, const std::string& what) {
    errors.push_back(source + ": key '" + key + "': " + what);
  }

  bool string(const cv::FileNode& n, const std::string& key, std::string& out, bool required) {
    if (n.empty() || n.isNone()) {
      if (required) error(key, "missing; expected a string");
      return false;
    }
    if (!n.isString()) {
      error(key, "expected a string");
      return false;
    }
    out = static_cast<std::string>(n);
    return true;
  }
  bool number(const cv::FileNode& n, const std::string& key, double& out, bool required) {
    if (n.empty() || n.isNone()) {
      if (required) error(key, "missing; expected a number");
      return false;
    }
    if (!n.isReal() && !n.isInt()) {
      error(key, "expected a number");
      return false;
    }
    out = static_cast<double>(n);
    if (!std::isfinite(out)) {
      error(key, "expected a finite number");
      return false;
    }
    return true;
  }
  bool integer(const cv::FileNode& n, const std::string& key, int& out) {
    if (n.empty() || n.isNone()) {
      error(key, "missing; expected an integer");
      return false;
    }
    if (!n.isInt()) {
      error(key, "expected an integer");
      return false;
    }
    out = static_cast<int>(n);
    return true;
  }
  bool numbers(const cv::FileNode& n, const std::string& key, std::size_t count, std::vector<double>& out) {
    if (!n.isSeq() || n.size() != count) {
      error(key, "expected a sequence of " + std::to_string(count) + " numbers");
      return false;
    }
    out.assign(count, 0.0);
    bool ok = true;
    for (std::size_t i = 0; i < count; ++i) {
      ok = number(n[static_cast<int>(i)], key + "[" + std::to_string(i) + "]", out[i], true) && ok;
    }
    return ok;
  }
  bool order(const cv::FileNode& n, const std::string& key, EulerOrder& out) {
    std::string s;
    if (!string(n, key, s, true)) return false;
    try {
      out = parse_euler_order(s);
      return true;
    } catch (const InvalidArgument& e) {
      error(key, e.what());
      return false;
    }
  }
};

std::string idx(const std::string& key, int i) {
  return key + "[" + std::to_string(i) + "]";
}

BodyModel parse(const cv::FileStorage& fs, const std::string& source) {
  Reader r{source, {}};
  BodyModel m;
  const cv::FileNode root = fs.root();
  r.string(root["name"], "name", m.name, true);
  r.string(root["description"], "description", m.description, false);
  if (r.number(root["length_scale"], "length_scale", m.length_scale, true) && !(m.length_scale > 0.0)) {
    r.error("length_scale", "expected metres per BVH unit > 0");
  }
  std::string up = "Y";
  r.string(root["up_axis"], "up_axis", up, false);
  if (up == "Y" || up == "y") {
    m.up_axis = UpAxis::kY;
  } else if (up == "Z" || up == "z") {
    m.up_axis = UpAxis::kZ;
  } else {
    r.error("up_axis", "'" + up + "'; expected Y or Z");
  }

  const cv::FileNode ref = root["reference_pose"];
  if (!ref.empty() && !ref.isNone()) {
    if (!ref.isSeq()) {
      r.error("reference_pose", "expected a sequence of { joint, wxyz } or { joint, order, degrees }");
    } else {
      for (int i = 0; i < static_cast<int>(ref.size()); ++i) {
        const std::string key = idx("reference_pose", i);
        const cv::FileNode e = ref[i];
        ReferenceRotation rr;
        r.string(e["joint"], key + ".joint", rr.joint, true);
        std::vector<double> v;
        if (!e["wxyz"].empty()) {
          if (r.numbers(e["wxyz"], key + ".wxyz", 4, v)) {
            const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
            if (std::abs(q.norm() - 1.0) > 1e-3) {
              r.error(key + ".wxyz",
                      "quaternion norm " + std::to_string(q.norm()) + "; expected a unit quaternion");
            }
            rr.rotation = q.normalized();
          }
        } else if (!e["degrees"].empty()) {
          EulerOrder o;
          if (r.order(e["order"], key + ".order", o) && r.numbers(e["degrees"], key + ".degrees", 3, v)) {
            rr.rotation = euler_to_quaternion(Eigen::Vector3d(v[0], v[1], v[2]) * kRadPerDeg, o);
          }
        } else {
          r.error(key, "expected 'wxyz: [w, x, y, z]' or 'order' + 'degrees: [a, b, c]'");
        }
        m.reference_pose.push_back(rr);
      }
    }
  }

  const cv::FileNode joints = root["joints"];
  if (!joints.isSeq() || joints.size() == 0) {
    r.error("joints", "missing or empty; expected a sequence of anatomical joints");
  } else {
    for (int i = 0; i < static_cast<int>(joints.size()); ++i) {
      const std::string key = idx("joints", i);
      const cv::FileNode j = joints[i];
      BodyJoint bj;
      r.string(j["name"], key + ".name", bj.name, true);
      std::string chain;
      if (r.string(j["chain"], key + ".chain", chain, true)) {
        const auto c = parse_chain(chain);
        if (c) {
          bj.chain = *c;
        } else {
          r.error(key + ".chain",
                  "'" + chain + "'; expected torso, left_arm, right_arm, left_leg or right_leg");
        }
      }
      const cv::FileNode sk = j["skeleton"];
      if (sk.isString()) {
        bj.skeleton_joints.push_back(static_cast<std::string>(sk));
      } else if (sk.isSeq() && sk.size() > 0) {
        for (int k = 0; k < static_cast<int>(sk.size()); ++k) {
          std::string s;
          if (r.string(sk[k], idx(key + ".skeleton", k), s, true)) bj.skeleton_joints.push_back(s);
        }
      } else {
        r.error(key + ".skeleton",
                "missing; expected a skeleton joint name or a sequence of them (parent first)");
      }
      r.order(j["order"], key + ".order", bj.order);
      const cv::FileNode dofs = j["dofs"];
      if (!dofs.isSeq() || dofs.size() == 0) {
        r.error(key + ".dofs", "missing or empty; expected a sequence of { name, component }");
      } else {
        for (int k = 0; k < static_cast<int>(dofs.size()); ++k) {
          const std::string dk = idx(key + ".dofs", k);
          BodyDof d;
          r.string(dofs[k]["name"], dk + ".name", d.name, true);
          if (r.integer(dofs[k]["component"], dk + ".component", d.component) &&
              (d.component < 0 || d.component > 2)) {
            r.error(dk + ".component", std::to_string(d.component) + "; expected 0, 1 or 2");
          }
          bj.dofs.push_back(d);
        }
      }
      m.joints.push_back(std::move(bj));
    }
  }
  if (r.errors.empty()) {
    for (const std::string& p : m.problems()) {
      r.errors.push_back(source + ": ");
      r.errors.back() += p;
    }
  }
  if (!r.errors.empty()) {
    std::string msg = "invalid body model (" + std::to_string(r.errors.size()) + " problem" +
                      (r.errors.size() == 1 ? "" : "s") + "):";
    for (const std::string& e : r.errors) msg += "\n  " + e;
    throw FormatError(msg);
  }
  return m;
}

}  // namespace

BodyModel parse_body_model(const std::string& yaml_text, const std::string& source) {
  std::string text = yaml_text;
  if (text.rfind("%YAML", 0) != 0) text = "%YAML:1.0\n" + text;
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw FormatError(source + ": not valid YAML: " + e.what());
  }
  if (!fs.isOpened()) throw FormatError(source + ": not valid YAML");
  return parse(fs, source);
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
