// All of a run's outputs, or none of them. A tool registers its input files and its output paths
// right after parsing its command line, before any work: every output path is checked then (its
// folder exists and is writable, it is not a folder, it does not resolve to an input file or to
// another output). The run stages its files as it produces them (temporary files next to the
// targets) and commits them together at the end; a run that fails before commit() leaves no new
// file, no new folder and every existing file as it was.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace imupose::io {

class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  /// Removes every staged file and every folder the set created, unless committed.
  ~OutputSet();

  /// An input file of the run (`option` names it in messages, e.g. "--csv"); no output may be it.
  void add_input(const std::string& option, const std::string& path);
  /// An output file. Throws InvalidArgument naming `option` and the path when it is empty, a folder,
  /// in a folder that does not exist or cannot be written, an input file or another output.
  void add_file(const std::string& option, const std::string& path);
  /// An output folder, created at the first staged file inside it when missing (its nearest existing
  /// parent must be a writable folder). The files staged in it must not be input files either.
  void add_folder(const std::string& option, const std::string& path);

  /// Stages `content` for `path`, a registered output file or a file in a registered output folder.
  void stage(const std::string& path, const std::string& content);
  /// Stages a file that `write` writes to the temporary path it is given (for writers that take a
  /// path, e.g. save_model). Throws what `write` throws, after removing the temporary.
  void stage_with(const std::string& path, const std::function<void(const std::string& tmp)>& write);

  /// Renames every staged file over its target, in staging order; returns the targets.
  std::vector<std::string> commit();

 private:
  struct Named {
    std::string option, path, resolved;
  };
  struct Staged {
    std::string tmp, target;
  };
  void check_not_input(const std::string& option, const std::string& path) const;
  void check_distinct_output(const std::string& option, const std::string& resolved) const;
  std::string prepare_target(const std::string& path);

  std::vector<Named> inputs_, files_, folders_;
  std::vector<Staged> staged_;
  std::vector<std::string> created_folders_;
  bool committed_ = false;
};

}  // namespace imupose::io
