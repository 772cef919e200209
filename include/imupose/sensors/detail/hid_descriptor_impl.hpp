// Implementation of HidDescriptor::parse and the HID Sensor locator (included by hid_descriptor.hpp).
#pragma once

#include <cstdio>
#include <string>

#include "imupose/sensors/hid_descriptor.hpp"

namespace imupose {
namespace detail {

// Limits that keep a hostile descriptor from exhausting memory; real devices stay far below them.
inline constexpr std::size_t kHidMaxGlobalStack = 16;  // Push depth
inline constexpr std::size_t kHidMaxCollectionDepth = 32;
inline constexpr std::size_t kHidMaxLocalUsages = 12288;        // usages per main item (Linux HID_MAX_USAGES)
inline constexpr std::uint32_t kHidMaxReportBits = 8U * 4095U;  // hidraw report buffer: 4096 bytes incl. id
inline constexpr std::size_t kHidMaxFields = 8192;

struct HidGlobalState {
  std::uint16_t usage_page = 0;
  std::int64_t logical_min = 0;
  std::int64_t logical_max = 0;
  std::uint32_t logical_max_unsigned = 0;  // the Logical Maximum bytes read unsigned (see main_item)
  std::int64_t physical_min = 0;
  std::int64_t physical_max = 0;
  std::uint32_t physical_max_unsigned = 0;
  int unit_exponent = 0;
  std::uint32_t unit = 0;
  std::uint32_t report_size = 0;
  std::uint8_t report_id = 0;
  std::uint32_t report_count = 0;
};

struct HidLocalUsage {
  std::uint32_t min = 0;
  std::uint32_t max = 0;
  bool extended = false;  // 4-byte usage: carries its own page
};

inline const char* hid_item_name(int type, int tag) noexcept {
  static const char* const kMain[16] = {nullptr,          nullptr, nullptr, nullptr,  nullptr,      nullptr,
                                        nullptr,          nullptr, "Input", "Output", "Collection", "Feature",
                                        "End Collection", nullptr, nullptr, nullptr};
  static const char* const kGlobal[16] = {"Usage Page",
                                          "Logical Minimum",
                                          "Logical Maximum",
                                          "Physical Minimum",
                                          "Physical Maximum",
                                          "Unit Exponent",
                                          "Unit",
                                          "Report Size",
                                          "Report ID",
                                          "Report Count",
                                          "Push",
                                          "Pop",
                                          nullptr,
                                          nullptr,
                                          nullptr,
                                          nullptr};
  static const char* const kLocal[16] = {"Usage",
                                         "Usage Minimum",
                                         "Usage Maximum",
                                         "Designator Index",
                                         "Designator Minimum",
                                         "Designator Maximum",
                                         nullptr,
                                         "String Index",
                                         "String Minimum",
                                         "String Maximum",
                                         "Delimiter",
                                         nullptr,
                                         nullptr,
                                         nullptr,
                                         nullptr,
                                         nullptr};
  const char* n = nullptr;
  if (type == 0) n = kMain[tag];
  if (type == 1) n = kGlobal[tag];
  if (type == 2) n = kLocal[tag];
  if (n != nullptr) return n;
  switch (type) {
    case 0:
      return "reserved main item";
    case 1:
      return "reserved global item";
    case 2:
      return "reserved local item";
    default:
      return "reserved item type";
  }
}

[[noreturn]] inline void hid_fail(std::size_t offset, const char* item, std::uint8_t prefix,
                                  const std::string& what) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%02X", prefix);
  throw FormatError("HID report descriptor at byte " + std::to_string(offset) + ": " + item + " (" + buf +
                    "): " + what);
}

inline std::int64_t hid_signed_item(std::uint32_t v, std::size_t size) noexcept {
  switch (size) {
    case 1:
      return static_cast<std::int8_t>(static_cast<std::uint8_t>(v));
    case 2:
      return static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
    case 4:
      return static_cast<std::int32_t>(v);
    default:
      return 0;
  }
}

}  // namespace detail

inline HidDescriptor HidDescriptor::parse(const std::uint8_t* data, std::size_t size) {
  using detail::hid_fail;
  HidDescriptor d;
  detail::HidGlobalState g;
  std::vector<detail::HidGlobalState> stack;
  std::vector<detail::HidLocalUsage> usages;
  bool have_usage_min = false;
  detail::HidLocalUsage pending_min;
  std::vector<int> open;  // collection stack
  bool any_id_less_field = false;

  auto report_for = [&](HidReportKind kind, std::uint8_t id) -> HidReportLayout& {
    for (auto& r : d.reports_)
      if (r.kind == kind && r.report_id == id) return r;
    HidReportLayout r;
    r.kind = kind;
    r.report_id = id;
    d.reports_.push_back(r);
    return d.reports_.back();
  };
  auto resolved_usages = [&]() {
    std::vector<HidUsageRange> out;
    out.reserve(usages.size());
    for (const auto& u : usages) {
      const std::uint32_t page = static_cast<std::uint32_t>(g.usage_page) << 16U;
      out.push_back(u.extended ? HidUsageRange{u.min, u.max} : HidUsageRange{page | u.min, page | u.max});
    }
    return out;
  };

  std::size_t pos = 0;
  while (pos < size) {
    const std::size_t at = pos;
    const std::uint8_t prefix = data[pos];
    if (prefix == 0xFE) {  // long item: 0xFE bDataSize bLongItemTag data[bDataSize]
      if (size - pos < 3)
        hid_fail(at, "Long item", prefix,
                 "truncated header: need 3 bytes, " + std::to_string(size - pos) + " left");
      const std::size_t n = data[pos + 1];
      if (size - pos - 3 < n)
        hid_fail(at, "Long item", prefix,
                 "truncated data: need " + std::to_string(n) + " bytes, " + std::to_string(size - pos - 3) +
                     " left");
      pos += 3 + n;  // no long-item tags are defined; skip
      continue;
    }
    const std::size_t nbytes = (prefix & 3U) == 3U ? 4U : (prefix & 3U);
    const int type = (prefix >> 2U) & 3;
    const int tag = prefix >> 4U;
    const char* name = detail::hid_item_name(type, tag);
    if (size - pos - 1 < nbytes)
      hid_fail(at, name, prefix,
               "truncated: need " + std::to_string(nbytes) + " data bytes, " +
                   std::to_string(size - pos - 1) + " left");
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < nbytes; ++i) v |= static_cast<std::uint32_t>(data[pos + 1 + i]) << (8U * i);
    pos += 1 + nbytes;

    if (type == 0) {  // ---- main ----
      switch (tag) {
        case 8:     // Input
        case 9:     // Output
        case 11: {  // Feature
          const HidReportKind kind = tag == 8   ? HidReportKind::kInput
                                     : tag == 9 ? HidReportKind::kOutput
                                                : HidReportKind::kFeature;
          if (have_usage_min) hid_fail(at, name, prefix, "Usage Minimum without a Usage Maximum before it");
          if (g.report_size > 32)
            hid_fail(at, name, prefix, "Report Size " + std::to_string(g.report_size) + " exceeds 32 bits");
          if (d.uses_report_ids_ && g.report_id == 0)
            hid_fail(at, name, prefix, "main item without a Report ID in a descriptor that uses report IDs");
          if (d.fields_.size() >= detail::kHidMaxFields) hid_fail(at, name, prefix, "too many main items");
          HidReportLayout& r = report_for(kind, g.report_id);
          const std::uint64_t bits = static_cast<std::uint64_t>(g.report_size) * g.report_count;
          if (r.bit_size + bits > detail::kHidMaxReportBits)
            hid_fail(at, name, prefix,
                     std::string(to_string(kind)) + " report " + std::to_string(g.report_id) +
                         " grows beyond " + std::to_string(detail::kHidMaxReportBits / 8U) + " bytes");
          HidField f;
          f.kind = kind;
          f.report_id = g.report_id;
          f.bit_offset = r.bit_size;
          f.bit_size = g.report_size;
          f.count = g.report_count;
          f.flags = v;
          f.logical_min = g.logical_min;
          // Many descriptors write an unsigned maximum in the shortest form (0x25 0xFF for 255 with a
          // minimum of 0); read signed, it would fall below the minimum, so take it unsigned then.
          f.logical_max = g.logical_max < g.logical_min ? static_cast<std::int64_t>(g.logical_max_unsigned)
                                                        : g.logical_max;
          f.physical_min = g.physical_min;
          f.physical_max = g.physical_max < g.physical_min
                               ? static_cast<std::int64_t>(g.physical_max_unsigned)
                               : g.physical_max;
          f.unit = g.unit;
          f.unit_exponent = g.unit_exponent;
          f.collection = open.empty() ? -1 : open.back();
          f.usages = resolved_usages();
          f.offset = at;
          r.bit_size += static_cast<std::uint32_t>(bits);
          r.fields.push_back(d.fields_.size());
          if (g.report_id == 0) any_id_less_field = true;
          d.fields_.push_back(std::move(f));
          break;
        }
        case 10: {  // Collection
          if (open.size() >= detail::kHidMaxCollectionDepth)
            hid_fail(at, name, prefix, "collections nested too deeply");
          if (have_usage_min) hid_fail(at, name, prefix, "Usage Minimum without a Usage Maximum before it");
          HidCollection c;
          const auto u = resolved_usages();
          c.usage = u.empty() ? 0 : u.front().min;
          c.type = static_cast<std::uint8_t>(v & 0xFFU);
          c.parent = open.empty() ? -1 : open.back();
          c.offset = at;
          open.push_back(static_cast<int>(d.collections_.size()));
          d.collections_.push_back(c);
          break;
        }
        case 12:  // End Collection
          if (open.empty()) hid_fail(at, name, prefix, "End Collection without an open Collection");
          open.pop_back();
          break;
        default:
          hid_fail(at, name, prefix, "unknown main item tag " + std::to_string(tag));
      }
      usages.clear();  // local state ends with every main item (§6.2.2.8)
      have_usage_min = false;
    } else if (type == 1) {  // ---- global ----
      switch (tag) {
        case 0:
          if (nbytes > 2) hid_fail(at, name, prefix, "usage page wider than 16 bits");
          g.usage_page = static_cast<std::uint16_t>(v);
          break;
        case 1:
          g.logical_min = detail::hid_signed_item(v, nbytes);
          break;
        case 2:
          g.logical_max = detail::hid_signed_item(v, nbytes);
          g.logical_max_unsigned = v;
          break;
        case 3:
          g.physical_min = detail::hid_signed_item(v, nbytes);
          break;
        case 4:
          g.physical_max = detail::hid_signed_item(v, nbytes);
          g.physical_max_unsigned = v;
          break;
        case 5:
          // The spec's encoding is a 4-bit two's-complement nibble (0x0E = -2); some firmware writes a
          // full signed byte (0xFE = -2). Values 0..15 are the nibble; anything wider is sign-extended.
          if (v <= 0xFU) {
            g.unit_exponent = v >= 8U ? static_cast<int>(v) - 16 : static_cast<int>(v);
          } else {
            const std::int64_t e = detail::hid_signed_item(v, nbytes);
            if (e < -38 || e > 38)
              hid_fail(at, name, prefix, "exponent " + std::to_string(e) + " out of range");
            g.unit_exponent = static_cast<int>(e);
          }
          break;
        case 6:
          g.unit = v;
          break;
        case 7:
          g.report_size = v;
          break;
        case 8:
          if (v == 0 || v > 255)
            hid_fail(at, name, prefix, "report ID " + std::to_string(v) + " (valid: 1..255)");
          if (any_id_less_field) hid_fail(at, name, prefix, "Report ID after main items that had none");
          d.uses_report_ids_ = true;
          g.report_id = static_cast<std::uint8_t>(v);
          break;
        case 9:
          if (v > 0xFFFFU) hid_fail(at, name, prefix, "report count " + std::to_string(v) + " too large");
          g.report_count = v;
          break;
        case 10:
          if (stack.size() >= detail::kHidMaxGlobalStack) hid_fail(at, name, prefix, "global stack overflow");
          stack.push_back(g);
          break;
        case 11:
          if (stack.empty()) hid_fail(at, name, prefix, "Pop without a matching Push");
          g = stack.back();
          stack.pop_back();
          break;
        default:
          hid_fail(at, name, prefix, "unknown global item tag " + std::to_string(tag));
      }
    } else if (type == 2) {  // ---- local ----
      switch (tag) {
        case 0:
        case 1:
        case 2: {
          if (nbytes == 0) hid_fail(at, name, prefix, "usage item without data");
          const detail::HidLocalUsage u{v, v, nbytes == 4};
          if (tag == 0) {
            if (usages.size() >= detail::kHidMaxLocalUsages) hid_fail(at, name, prefix, "too many usages");
            usages.push_back(u);
          } else if (tag == 1) {
            if (have_usage_min) hid_fail(at, name, prefix, "second Usage Minimum before a Usage Maximum");
            pending_min = u;
            have_usage_min = true;
          } else {
            if (!have_usage_min) hid_fail(at, name, prefix, "Usage Maximum without a Usage Minimum");
            // A 4-byte bound carries its page; a 2-byte bound shares the other bound's page.
            detail::HidLocalUsage r = pending_min;
            if (pending_min.extended && !u.extended) {
              r.max = (pending_min.min & 0xFFFF0000U) | u.max;
            } else if (!pending_min.extended && u.extended) {
              r.extended = true;
              r.min = (u.max & 0xFFFF0000U) | pending_min.min;
              r.max = u.max;
            } else {
              r.max = u.max;
            }
            if (r.extended && (r.min >> 16U) != (r.max >> 16U))
              hid_fail(at, name, prefix, "usage range spans usage pages");
            if (r.max < r.min)
              hid_fail(
                  at, name, prefix,
                  "Usage Maximum " + std::to_string(r.max) + " below Usage Minimum " + std::to_string(r.min));
            if (usages.size() >= detail::kHidMaxLocalUsages) hid_fail(at, name, prefix, "too many usages");
            usages.push_back(r);
            have_usage_min = false;
          }
          break;
        }
        case 3:
        case 4:
        case 5:
        case 7:
        case 8:
        case 9:
        case 10:  // designators, strings, delimiters: no bearing on the report layout
          break;
        default:
          hid_fail(at, name, prefix, "unknown local item tag " + std::to_string(tag));
      }
    } else {
      hid_fail(at, name, prefix, "reserved item type 3");
    }
  }
  if (!open.empty()) {
    const auto& c = d.collections_[static_cast<std::size_t>(open.back())];
    hid_fail(c.offset, "Collection", data[c.offset],
             "not closed by an End Collection before the end of the descriptor");
  }
  return d;
}

inline const HidField* HidDescriptor::find_field(HidReportKind kind, std::uint32_t usage,
                                                 int within) const noexcept {
  for (const auto& f : fields_) {
    if (f.kind != kind || f.is_constant() || f.count == 0 || f.bit_size == 0) continue;
    if (within >= 0 && !is_within(f.collection, within)) continue;
    if (f.is_variable()) {
      for (std::uint32_t i = 0; i < f.count; ++i)
        if (f.usage_at(i) == usage) return &f;
    } else if (f.collection >= 0 && collections_[static_cast<std::size_t>(f.collection)].usage == usage) {
      return &f;  // named array: the selector's usage is its Logical collection's
    } else if (f.usage_index(usage) >= 0) {
      return &f;
    }
  }
  return nullptr;
}

inline std::optional<HidValueLocator> HidDescriptor::find_value(HidReportKind kind, std::uint32_t usage,
                                                                int within) const noexcept {
  const HidField* f = find_field(kind, usage, within);
  if (f == nullptr) return std::nullopt;
  if (f->is_variable()) {
    for (std::uint32_t i = 0; i < f->count; ++i)
      if (f->usage_at(i) == usage) return locator(*f, i);
  }
  return locator(*f, 0);
}

namespace detail {
/// Logical value selecting `choice` in a selector property: a named array reports the index of the
/// enumerator in its usage list offset by the logical minimum (as the Linux hid-sensor-hub driver
/// writes it); a plain variable field holding the property usage gets the enumerator's offset from
/// the property's first enumerator (`first`).
inline HidPropertyWrite hid_selector_write(const HidDescriptor& d, std::uint32_t property,
                                           std::uint32_t choice, std::uint32_t first, int within) {
  HidPropertyWrite w;
  const HidField* f = d.find_field(HidReportKind::kFeature, property, within);
  if (f == nullptr) return w;
  const std::int64_t idx = f->usage_index(choice);
  if (!f->is_variable() && idx >= 0) {
    w.where = HidDescriptor::locator(*f, 0);
    w.value = f->logical_min + idx;
  } else {
    auto loc = d.find_value(HidReportKind::kFeature, property, within);
    if (!loc) return w;
    w.where = *loc;
    w.value = f->logical_min + static_cast<std::int64_t>(choice - first);
  }
  return w;
}
}  // namespace detail

inline std::string hid_usage_text(std::uint32_t usage) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%02X:0x%04X", usage >> 16U, usage & 0xFFFFU);
  return buf;
}

namespace detail {

/// One orientation data field poseserver reads: its usage, its name in messages, how many values.
struct HidOrientationUsage {
  std::uint32_t usage;
  const char* name;
  std::uint32_t count;
};

/// Finds the `want.count` values of data usage `want.usage` inside collection `c` and writes their
/// locators to `out`. The values are the elements whose usage (HidField::usage_at) is `want.usage`,
/// in descriptor order, of the collection's Data, Absolute input fields, Variable or Array alike.
/// Returns "" on success, else what is missing or unsupported, naming usage, report id, flag or size.
inline std::string hid_locate_values(const HidDescriptor& d, int c, const HidOrientationUsage& want,
                                     HidValueLocator* out) {
  const std::string what = std::string(want.name) + " field (" + hid_usage_text(want.usage) + ")";
  std::uint64_t total = 0;
  std::size_t fields = 0;
  const HidField* first = nullptr;
  std::string unusable;  // why the first field holding the usage cannot be read
  for (const auto& f : d.fields()) {
    if (f.kind != HidReportKind::kInput || f.usage_index(want.usage) < 0 || !d.is_within(f.collection, c))
      continue;
    std::uint64_t elements = 0;
    for (std::uint32_t i = 0; i < f.count; ++i) elements += f.usage_at(i) == want.usage ? 1U : 0U;
    if (elements == 0) continue;
    const std::string where = " (input report " + std::to_string(f.report_id) + ", descriptor byte " +
                              std::to_string(f.offset) + ")";
    std::string flaw;
    if (f.is_constant()) {
      flaw = " is Constant, need Data";
    } else if ((f.flags & hid_flags::kRelative) != 0U) {
      flaw = " is Relative, need Absolute";
    } else if (f.bit_size < 2U) {
      flaw = " has report size " + std::to_string(f.bit_size) + " bits, need 2 to 32";
    }
    if (!flaw.empty()) {
      if (unusable.empty()) unusable = what + flaw + where;
      continue;
    }
    if (first == nullptr) first = &f;
    ++fields;
    for (std::uint32_t i = 0; i < f.count; ++i) {
      if (f.usage_at(i) != want.usage) continue;
      if (total < want.count) out[total] = HidDescriptor::locator(f, i);
      ++total;
    }
  }
  if (total == 0)
    return unusable.empty()
               ? "no " + std::string(want.name) + " (" + hid_usage_text(want.usage) + ") input field"
               : unusable;
  const std::string need = ", need " + std::to_string(want.count);
  if (total != want.count) {
    if (fields == 1)
      return what + " has report count " + std::to_string(first->count) + need + " (input report " +
             std::to_string(first->report_id) + ", descriptor byte " + std::to_string(first->offset) + ")";
    return what + " has " + std::to_string(total) + " values in " + std::to_string(fields) + " input fields" +
           need;
  }
  for (std::uint32_t k = 1; k < want.count; ++k)
    if (out[k].report_id != out[0].report_id)
      return what + " values are split across input reports " + std::to_string(out[0].report_id) + " and " +
             std::to_string(out[k].report_id) + ", need one report";
  return "";
}

/// Tilt X, Y, Z: three one-value fields that must share one input report.
inline std::string hid_locate_tilt(const HidDescriptor& d, int c, HidValueLocator (&out)[3]) {
  static const HidOrientationUsage kAxes[3] = {{hid_sensor::kTiltX, "tilt X", 1},
                                               {hid_sensor::kTiltY, "tilt Y", 1},
                                               {hid_sensor::kTiltZ, "tilt Z", 1}};
  for (int a = 0; a < 3; ++a) {
    std::string problem = hid_locate_values(d, c, kAxes[a], &out[a]);
    if (!problem.empty()) return problem;
  }
  if (out[1].report_id != out[0].report_id || out[2].report_id != out[0].report_id)
    return "tilt X/Y/Z fields are in input reports " + std::to_string(out[0].report_id) + ", " +
           std::to_string(out[1].report_id) + ", " + std::to_string(out[2].report_id) + ", need one report";
  return "";
}

/// True when collection `c` holds an input field listing `usage` (to tell "absent" from "broken").
inline bool hid_declares_input(const HidDescriptor& d, int c, std::uint32_t usage) noexcept {
  for (const auto& f : d.fields())
    if (f.kind == HidReportKind::kInput && f.usage_index(usage) >= 0 && d.is_within(f.collection, c))
      return true;
  return false;
}

/// The orientation data of collection `c`, most complete representation first; "" on success, else
/// why none is usable.
inline std::string hid_locate_orientation(const HidDescriptor& d, int c, HidSensorLayout& s) {
  using Rep = HidSensorLayout::Representation;
  const std::string q = hid_locate_values(d, c, {hid_sensor::kQuaternion, "quaternion", 4}, s.quaternion);
  if (q.empty()) {
    s.representation = Rep::kQuaternion;
    s.input_report_id = s.quaternion[0].report_id;
    return "";
  }
  const std::string m =
      hid_locate_values(d, c, {hid_sensor::kRotationMatrix, "rotation matrix", 9}, s.rotation_matrix);
  if (m.empty()) {
    s.representation = Rep::kRotationMatrix;
    s.input_report_id = s.rotation_matrix[0].report_id;
    return "";
  }
  const std::string t = hid_locate_tilt(d, c, s.tilt);
  if (t.empty()) {
    s.representation = Rep::kTilt;
    s.input_report_id = s.tilt[0].report_id;
    return "";
  }
  // Name the problems of the representations the collection declares; if it declares none, say so.
  std::string why;
  auto add = [&](bool declared, const std::string& problem) {
    if (declared) why += (why.empty() ? "" : "; ") + problem;
  };
  add(hid_declares_input(d, c, hid_sensor::kQuaternion), q);
  add(hid_declares_input(d, c, hid_sensor::kRotationMatrix), m);
  add(hid_declares_input(d, c, hid_sensor::kTiltX) || hid_declares_input(d, c, hid_sensor::kTiltY) ||
          hid_declares_input(d, c, hid_sensor::kTiltZ),
      t);
  if (why.empty())
    why =
        "no quaternion (0x20:0x0483), rotation matrix (0x20:0x0482) or tilt X/Y/Z (0x20:0x047F..0x0481) "
        "input field";
  return why;
}

}  // namespace detail

inline HidOrientationSearch search_hid_orientation_sensors(const HidDescriptor& d) {
  HidOrientationSearch result;
  const auto& cols = d.collections();
  for (std::size_t ci = 0; ci < cols.size(); ++ci) {
    const std::uint32_t u = cols[ci].usage;
    if (u != hid_sensor::kInclinometer3D && u != hid_sensor::kDeviceOrientation) continue;
    const int c = static_cast<int>(ci);
    HidSensorLayout s;
    s.collection = c;
    s.kind = u == hid_sensor::kInclinometer3D ? HidSensorLayout::Kind::kInclinometer3D
                                              : HidSensorLayout::Kind::kDeviceOrientation;
    const std::string problem = detail::hid_locate_orientation(d, c, s);
    if (!problem.empty()) {
      result.refusals.push_back(std::string(to_string(s.kind)) + " collection (" + hid_usage_text(u) +
                                ") at descriptor byte " + std::to_string(cols[ci].offset) + ": " + problem);
      continue;
    }
    const HidReportLayout* in = d.find_report(HidReportKind::kInput, s.input_report_id);
    s.input_wire_size = in != nullptr ? in->wire_size(d.uses_report_ids()) : 0;
    if (auto iv = d.find_value(HidReportKind::kFeature, hid_sensor::kReportInterval, c))
      s.report_interval = *iv;
    s.power_full = detail::hid_selector_write(d, hid_sensor::kPowerState, hid_sensor::kPowerStateD0Full,
                                              hid_usage(hid_sensor::kPage, 0x850), c);
    s.report_all = detail::hid_selector_write(d, hid_sensor::kReportState, hid_sensor::kReportStateAllEvents,
                                              hid_sensor::kReportStateNoEvents, c);
    const HidValueLocator* any = s.report_interval.valid() ? &s.report_interval
                                 : s.power_full.valid()    ? &s.power_full.where
                                 : s.report_all.valid()    ? &s.report_all.where
                                                           : nullptr;
    if (any != nullptr) {
      s.feature_report_id = any->report_id;
      const HidReportLayout* fr = d.find_report(HidReportKind::kFeature, s.feature_report_id);
      s.feature_wire_size = fr != nullptr ? fr->wire_size(d.uses_report_ids()) : 0;
    }
    result.sensors.push_back(s);
  }
  return result;
}

inline std::vector<HidSensorLayout> locate_hid_orientation_sensors(const HidDescriptor& d) {
  return search_hid_orientation_sensors(d).sensors;
}

}  // namespace imupose
