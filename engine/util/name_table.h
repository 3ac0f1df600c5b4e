#pragma once
// The one name table of an enum that is written or read as text (docs/architecture.md, "The
// session's stages"): `constexpr NamedValue<E> kNames[] = {{E::kA, "a"}, ...};` beside the enum's
// functions, which look names up here.

#include <cstddef>
#include <optional>
#include <string_view>

namespace saccade {

template <class E>
struct NamedValue {
  E value;
  const char* name;
};

/// The name of `value` in `table` ("?" for a value the table lacks).
template <class E, size_t N>
constexpr const char* NameIn(const NamedValue<E> (&table)[N], E value) {
  for (const auto& e : table)
    if (e.value == value) return e.name;
  return "?";
}

/// The value named `name` in `table`; nothing for any other name.
template <class E, size_t N>
constexpr std::optional<E> ValueIn(const NamedValue<E> (&table)[N], std::string_view name) {
  for (const auto& e : table)
    if (name == e.name) return e.value;
  return std::nullopt;
}

}  // namespace saccade
