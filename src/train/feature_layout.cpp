#include "train/feature_layout.hpp"

namespace imupose::train {
namespace {

bool layout_matches(const std::vector<std::string>& names, const std::vector<std::string>& suffixes,
                    std::vector<std::string>& sites) {
  sites.clear();
  if (names.empty() || names.size() % suffixes.size() != 0) return false;
  for (std::size_t i = 0; i < names.size(); i += suffixes.size()) {
    std::string site;
    for (std::size_t k = 0; k < suffixes.size(); ++k) {
      const std::string& n = names[i + k];
      const std::string& s = suffixes[k];
      if (n.size() <= s.size() || n.compare(n.size() - s.size(), s.size(), s) != 0) return false;
      const std::string this_site = n.substr(0, n.size() - s.size());
      if (k == 0) site = this_site;
      if (this_site != site) return false;
    }
    sites.push_back(site);
  }
  return true;
}

}  // namespace

FeatureLayout infer_feature_layout(const std::vector<std::string>& feature_names) {
  FeatureLayout layout;
  if (layout_matches(feature_names, {".pitch", ".roll"}, layout.sites)) {
    layout.representation = "pitch_roll";
  } else if (layout_matches(feature_names, {".gx", ".gy", ".gz"}, layout.sites)) {
    layout.representation = "gravity";
  } else {
    layout.sites.clear();
  }
  return layout;
}

}  // namespace imupose::train
