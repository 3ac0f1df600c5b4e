#pragma once
// Options declared once (docs/architecture.md, Options). Every options struct lists its fields in
// a static member template beside their declarations:
//
//   template <class Self, class V> static void Fields(Self& o, V& v) {
//     v.Field("pushes", o.pushes, Range{1, 1000}, "teacher moves in a session");
//     v.Field("foveal_rbmf", o.foveal_rbmf, "validate with the rigid body motion filter");
//     v.Group("validation", o.validation);  // an options struct with Fields of its own
//     v.Input("recogniser", o.recogniser);  // an input, not a parameter: no text form
//   }
//
// and from that one list come the range checks (CheckRanges), the JSON form (OptionsJson), the
// window's widgets (ui/parameters_panel.cpp) and the test that no member is left out of it
// (FieldLayout: the fields must tile the struct's bytes).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace saccade {

/// A field's valid values: between `min` and `max`, each bound included unless open.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;

  static constexpr Range AtLeast(double x) { return {x, std::numeric_limits<double>::infinity(), false, false}; }
  static constexpr Range Above(double x) { return {x, std::numeric_limits<double>::infinity(), true, false}; }

  bool Contains(double x) const { return (min_open ? x > min : x >= min) && (max_open ? x < max : x <= max); }
  /// ">= 1", "> 0", "in [0, 1]", "in (0, 1]".
  std::string Describe() const {
    if (max == std::numeric_limits<double>::infinity()) return (min_open ? "> " : ">= ") + Number(min);
    return std::string("in ") + (min_open ? "(" : "[") + Number(min) + ", " + Number(max) + (max_open ? ")" : "]");
  }
  static std::string Number(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", x);
    return text;
  }
};

/// The upper end of a count's range that only asks for a valid int.
inline constexpr double kAnyCount = std::numeric_limits<int>::max();

namespace option_fields {

inline nlohmann::json Value(bool v) { return v; }
inline nlohmann::json Value(int v) { return v; }
inline nlohmann::json Value(double v) { return v; }
inline nlohmann::json Value(float v) { return v; }
inline nlohmann::json Value(uint64_t v) { return v; }
inline nlohmann::json Value(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
template <size_t N>
nlohmann::json Value(const std::array<double, N>& v) {
  return nlohmann::json(std::vector<double>(v.begin(), v.end()));
}
/// Enums and lists of enums: by their names (the enum's header declares `Name(E)`).
template <class E>
requires std::is_enum_v<E> nlohmann::json Value(E e) { return Name(e); }
template <class E>
requires std::is_enum_v<E> nlohmann::json Value(const std::vector<E>& list) {
  nlohmann::json out = nlohmann::json::array();
  for (E e : list) out.push_back(Name(e));
  return out;
}

/// Writes the fields into a JSON object.
struct JsonWriter {
  nlohmann::json out = nlohmann::json::object();
  template <class T>
  void Field(const char* name, const T& v, const char*) {
    out[name] = Value(v);
  }
  template <class T>
  void Field(const char* name, const T& v, Range, const char*) {
    out[name] = Value(v);
  }
  template <class T>
  void Group(const char* name, const T& group);
  template <class T>
  void Input(const char*, const T&) {}
};

/// Throws std::invalid_argument for a field outside its range, named `prefix` + its name.
struct RangeChecker {
  std::string prefix;
  template <class T>
  void Field(const char*, const T&, const char*) {}
  template <class T>
  void Field(const char* name, const T& v, Range r, const char*) {
    const double x = static_cast<double>(v);
    if (!r.Contains(x))
      throw std::invalid_argument(prefix + name + " must be " + r.Describe() + " (it is " + Range::Number(x) + ")");
  }
  template <size_t N>
  void Field(const char* name, const std::array<double, N>& v, Range r, const char* meaning) {
    for (double x : v) Field(name, x, r, meaning);
  }
  template <class T>
  void Group(const char*, const T&) {}  // a group checks itself (its Check())
  template <class T>
  void Input(const char*, const T&) {}
};

/// Where each field lies in the struct (offset, size, alignment), to tell a field left out.
struct LayoutRecorder {
  const char* base = nullptr;
  struct Slot {
    std::string name;
    size_t offset, size, align;
  };
  std::vector<Slot> slots;
  template <class T>
  void Add(const char* name, const T& v) {
    slots.push_back({name, static_cast<size_t>(reinterpret_cast<const char*>(&v) - base), sizeof(T), alignof(T)});
  }
  template <class T>
  void Field(const char* name, const T& v, const char*) {
    Add(name, v);
  }
  template <class T>
  void Field(const char* name, const T& v, Range, const char*) {
    Add(name, v);
  }
  template <class T>
  void Group(const char* name, const T& v) {
    Add(name, v);
  }
  template <class T>
  void Input(const char* name, const T& v) {
    Add(name, v);
  }
};

template <class T>
void JsonWriter::Group(const char* name, const T& group) {
  JsonWriter w;
  T::Fields(group, w);
  out[name] = std::move(w.out);
}

}  // namespace option_fields

/// The JSON form of an options struct: every field by name, groups as objects.
template <class T>
nlohmann::json OptionsJson(const T& options) {
  option_fields::JsonWriter w;
  T::Fields(options, w);
  return std::move(w.out);
}

/// Checks the fields that have a range; `prefix` names the struct in the message ("learning: ").
template <class T>
void CheckRanges(const T& options, const std::string& prefix) {
  option_fields::RangeChecker c{prefix};
  T::Fields(options, c);
}

/// The fields that the list leaves out of `T`, as the byte ranges no field covers beyond alignment
/// padding ("after pushes: 8 bytes"); empty when the list covers the struct.
template <class T>
std::vector<std::string> FieldsLeftOut() {
  const T o{};
  option_fields::LayoutRecorder r;
  r.base = reinterpret_cast<const char*>(&o);
  T::Fields(o, r);
  std::sort(r.slots.begin(), r.slots.end(), [](const auto& a, const auto& b) { return a.offset < b.offset; });
  std::vector<std::string> gaps;
  size_t end = 0;
  std::string after = "the start";
  auto gap = [&](size_t next, size_t align) {
    const size_t padded = (end + align - 1) / align * align;
    if (next != padded) gaps.push_back("after " + after + ": " + std::to_string(next - end) + " bytes");
  };
  for (const auto& s : r.slots) {
    gap(s.offset, s.align);
    end = s.offset + s.size;
    after = s.name;
  }
  gap(sizeof(T), alignof(T));
  return gaps;
}

}  // namespace saccade
