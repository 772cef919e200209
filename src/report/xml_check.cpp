#include "report/xml_check.hpp"

#include <cctype>
#include <string_view>
#include <vector>

namespace imupose::report {

namespace {

bool name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == ':' || c == '.' ||
         (static_cast<unsigned char>(c) & 0x80) != 0;
}

// Text or attribute value: every '&' must start a known entity or a character reference.
bool check_entities(std::string_view s, std::string* why) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<') {
      *why = "'<' inside text or attribute value";
      return false;
    }
    if (s[i] != '&') continue;
    const std::size_t semi = s.find(';', i);
    if (semi == std::string_view::npos || semi - i > 10) {
      *why = "unterminated entity";
      return false;
    }
    const std::string_view ent = s.substr(i + 1, semi - i - 1);
    const bool known = ent == "amp" || ent == "lt" || ent == "gt" || ent == "quot" || ent == "apos" ||
                       (ent.size() > 1 && ent[0] == '#');
    if (!known) {
      *why = "unknown entity &" + std::string(ent) + ";";
      return false;
    }
    i = semi;
  }
  return true;
}

}  // namespace

XmlCheck check_xml(const std::string& text) {
  XmlCheck r;
  std::vector<std::string> stack;
  std::size_t i = 0;
  const std::size_t n = text.size();
  bool seen_root = false;
  auto fail = [&](std::size_t at, const std::string& what) {
    r.ok = false;
    r.error = what + " at byte " + std::to_string(at);
    return r;
  };
  while (i < n) {
    if (text[i] != '<') {
      const std::size_t next = text.find('<', i);
      const std::string_view chunk(text.data() + i, (next == std::string::npos ? n : next) - i);
      std::string why;
      if (!check_entities(chunk, &why)) return fail(i, why);
      if (stack.empty()) {
        for (char c : chunk) {
          if (std::isspace(static_cast<unsigned char>(c)) == 0)
            return fail(i, "text outside the root element");
        }
      }
      i = next == std::string::npos ? n : next;
      continue;
    }
    const std::size_t start = i;
    if (text.compare(i, 4, "<!--") == 0) {
      const std::size_t e = text.find("-->", i + 4);
      if (e == std::string::npos) return fail(start, "unterminated comment");
      i = e + 3;
      continue;
    }
    if (text.compare(i, 2, "<?") == 0) {
      const std::size_t e = text.find("?>", i + 2);
      if (e == std::string::npos) return fail(start, "unterminated processing instruction");
      i = e + 2;
      continue;
    }
    if (text.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t e = text.find("]]>", i + 9);
      if (e == std::string::npos) return fail(start, "unterminated CDATA");
      i = e + 3;
      continue;
    }
    if (text.compare(i, 2, "<!") == 0) {
      const std::size_t e = text.find('>', i + 2);
      if (e == std::string::npos) return fail(start, "unterminated declaration");
      i = e + 1;
      continue;
    }
    const bool closing = i + 1 < n && text[i + 1] == '/';
    i += closing ? 2 : 1;
    const std::size_t name_start = i;
    while (i < n && name_char(text[i])) ++i;
    if (i == name_start) return fail(start, "tag without a name");
    const std::string name = text.substr(name_start, i - name_start);
    if (closing) {
      while (i < n && std::isspace(static_cast<unsigned char>(text[i])) != 0) ++i;
      if (i >= n || text[i] != '>') return fail(start, "malformed closing tag </" + name);
      if (stack.empty() || stack.back() != name) {
        return fail(start, "closing tag </" + name + "> does not match " +
                               (stack.empty() ? std::string("anything") : "<" + stack.back() + ">"));
      }
      stack.pop_back();
      ++i;
      continue;
    }
    // attributes
    bool self_closing = false;
    std::vector<std::string> attr_names;
    while (true) {
      while (i < n && std::isspace(static_cast<unsigned char>(text[i])) != 0) ++i;
      if (i >= n) return fail(start, "unterminated tag <" + name);
      if (text[i] == '>') {
        ++i;
        break;
      }
      if (text[i] == '/') {
        if (i + 1 < n && text[i + 1] == '>') {
          self_closing = true;
          i += 2;
          break;
        }
        return fail(i, "stray '/' in tag <" + name);
      }
      const std::size_t a0 = i;
      while (i < n && name_char(text[i])) ++i;
      if (i == a0) return fail(i, "bad attribute in tag <" + name);
      const std::string an = text.substr(a0, i - a0);
      for (const auto& prev : attr_names)
        if (prev == an) return fail(a0, "duplicate attribute " + an);
      attr_names.push_back(an);
      while (i < n && std::isspace(static_cast<unsigned char>(text[i])) != 0) ++i;
      if (i >= n || text[i] != '=') return fail(i, "attribute " + an + " without '='");
      ++i;
      while (i < n && std::isspace(static_cast<unsigned char>(text[i])) != 0) ++i;
      if (i >= n || (text[i] != '"' && text[i] != '\''))
        return fail(i, "attribute " + an + " value not quoted");
      const char q = text[i];
      const std::size_t v0 = ++i;
      const std::size_t v1 = text.find(q, v0);
      if (v1 == std::string::npos) return fail(v0, "unterminated attribute value");
      std::string why;
      if (!check_entities(std::string_view(text.data() + v0, v1 - v0), &why)) return fail(v0, why);
      i = v1 + 1;
    }
    if (stack.empty()) {
      if (seen_root) return fail(start, "second root element <" + name + ">");
      seen_root = true;
      r.root = name;
    }
    ++r.elements;
    if (!self_closing) stack.push_back(name);
  }
  if (!stack.empty()) return fail(n, "unclosed element <" + stack.back() + ">");
  if (!seen_root) return fail(0, "no root element");
  r.ok = true;
  return r;
}

}  // namespace imupose::report
