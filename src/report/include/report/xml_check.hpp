// A tiny XML well-formedness check (tags balanced and properly nested, attributes quoted, entities
// known), enough to verify that the SVG files poseeval writes parse; not a validating parser.
#pragma once

#include <string>

namespace imupose::report {

struct XmlCheck {
  bool ok = false;
  std::string error;         ///< what is wrong and at which byte offset (empty when ok)
  std::string root;          ///< name of the root element
  std::size_t elements = 0;  ///< number of elements seen
};

XmlCheck check_xml(const std::string& text);

}  // namespace imupose::report
