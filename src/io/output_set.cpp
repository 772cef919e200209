#include "io/output_set.hpp"

#include "imupose/core/error.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "io/atomic_file.hpp"
#include "io/message_text.hpp"

namespace imupose::io {
namespace fs = std::filesystem;
namespace {

std::string quote_path(const std::string& path) {
  return "'" + excerpt(path, 4 * kMaxExcerptBytes) + "'";
}

std::string resolve(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::absolute(path).lexically_normal().string() : p.string();
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

// Writes and removes a probe file in `folder`: the only check that also sees read-only mounts, full
// quotas and ACLs, which permission bits do not tell.
void probe_writable(const std::string& option, const fs::path& folder, const std::string& what) {
  const std::string probe = (folder / (".imupose-probe." + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0)
    throw InvalidArgument(option + " " + quote_path(what) + ": cannot write in folder " +
                          quote_path(folder.string()) + ": " + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

fs::path folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

OutputSet::~OutputSet() {
  if (committed_) return;
  for (const auto& s : staged_) std::remove(s.tmp.c_str());
  std::error_code ec;
  for (auto it = created_folders_.rbegin(); it != created_folders_.rend(); ++it) fs::remove(*it, ec);
}

void OutputSet::add_input(const std::string& option, const std::string& path) {
  if (path.empty()) return;
  inputs_.push_back({option, path, resolve(path)});
  for (const auto& f : files_) check_not_input(f.option, f.path);
}

void OutputSet::check_not_input(const std::string& option, const std::string& path) const {
  const std::string r = resolve(path);
  for (const auto& in : inputs_)
    if (in.resolved == r || same_file(in.path, path))
      throw InvalidArgument(option + " " + quote_path(path) + " is the input file given as " + in.option +
                            ": choose another output name (the input is never overwritten)");
}

void OutputSet::check_distinct_output(const std::string& option, const std::string& resolved) const {
  for (const auto& f : files_)
    if (f.resolved == resolved)
      throw InvalidArgument(option + " and " + f.option + " name the same file " + quote_path(f.path));
}

void OutputSet::add_file(const std::string& option, const std::string& path) {
  if (path.empty()) throw InvalidArgument(option + ": empty file name");
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InvalidArgument(option + " " + quote_path(path) + " is a folder: give the name of a file to write");
  const fs::path folder = folder_of(path);
  if (!fs::is_directory(folder, ec))
    throw InvalidArgument(option + " " + quote_path(path) + ": folder " + quote_path(folder.string()) +
                          (fs::exists(folder, ec) ? " is not a folder" : " does not exist"));
  probe_writable(option, folder, path);
  check_not_input(option, path);
  const std::string r = resolve(path);
  check_distinct_output(option, r);
  files_.push_back({option, path, r});
}

void OutputSet::add_folder(const std::string& option, const std::string& path) {
  if (path.empty()) throw InvalidArgument(option + ": empty folder name");
  std::error_code ec;
  fs::path existing = fs::absolute(path, ec);
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw InvalidArgument(option + " " + quote_path(path) + ": " + quote_path(existing.string()) +
                          " is not a folder");
  probe_writable(option, existing, path);
  folders_.push_back({option, path, resolve(path)});
}

std::string OutputSet::prepare_target(const std::string& path) {
  const std::string r = resolve(path);
  const auto file =
      std::find_if(files_.begin(), files_.end(), [&](const Named& f) { return f.resolved == r; });
  if (file != files_.end()) return file->option;
  const std::string parent = resolve(folder_of(path).string());
  const auto folder =
      std::find_if(folders_.begin(), folders_.end(), [&](const Named& f) { return f.resolved == parent; });
  if (folder == folders_.end())
    throw Error("internal: output " + quote_path(path) + " was not registered before the run started");
  check_not_input(folder->option, path);
  std::error_code ec;
  if (!fs::is_directory(folder->path, ec)) {
    // Remember each level created, so a failed run removes exactly what it added.
    std::vector<fs::path> missing;
    for (fs::path p = fs::absolute(folder->path); !fs::exists(p, ec); p = p.parent_path())
      missing.push_back(p);
    fs::create_directories(folder->path, ec);
    if (ec)
      throw Error(folder->option + " " + quote_path(folder->path) +
                  ": cannot create the folder: " + ec.message());
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) created_folders_.push_back(it->string());
  }
  return folder->option;
}

void OutputSet::stage_with(const std::string& path,
                           const std::function<void(const std::string& tmp)>& write) {
  if (committed_) throw Error("internal: output set already committed");
  prepare_target(path);
  const std::string tmp = path + ".part." + std::to_string(::getpid());
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  staged_.push_back({tmp, path});
}

void OutputSet::stage(const std::string& path, const std::string& content) {
  stage_with(path, [&](const std::string& tmp) { write_file_atomic(tmp, content); });
}

std::vector<std::string> OutputSet::commit() {
  std::vector<std::string> targets;
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    if (std::rename(staged_[i].tmp.c_str(), staged_[i].target.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      const std::string target = staged_[i].target;
      // The files already moved stay (each is complete); the rest are dropped.
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(i));
      throw Error(target + ": cannot move the finished file into place: " + reason);
    }
    targets.push_back(staged_[i].target);
  }
  committed_ = true;
  return targets;
}

}  // namespace imupose::io
