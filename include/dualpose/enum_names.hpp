#pragma once
/// @file enum_names.hpp
/// One table per enumeration: each enumerator with its name (as written in files, flags, JSON and
/// logs) and a line of help. The name lookup, the parser, the count and every list of allowed
/// values are derived from the table, so an enumerator added to the enum and its table is known
/// everywhere at once. Constant-time, allocation-free lookups.
///
/// An enumeration takes part by specialising EnumTable next to its definition:
///   template <> struct EnumTable<Hold> {
///     static constexpr std::array<EnumEntry<Hold>, 4> entries{{{Hold::Forward, "forward", "..."}, ...}};
///   };
/// with the entries in enumerator order, the values 0, 1, 2, ... (checked at compile time).

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <type_traits>

namespace dualpose {

template <class E>
struct EnumEntry {
  E value;
  const char* name;  ///< stable: part of the files, flags and wire forms that carry it
  const char* help;  ///< one line, for --help and documentation
};

/// Specialised for each named enumeration (see the file comment).
template <class E>
struct EnumTable;

/// The number of enumerators of E.
template <class E>
inline constexpr std::size_t kEnumCount = EnumTable<E>::entries.size();

namespace detail {
template <class E>
constexpr bool is_dense_table() noexcept {
  for (std::size_t i = 0; i < kEnumCount<E>; ++i)
    if (static_cast<std::size_t>(EnumTable<E>::entries[i].value) != i) return false;
  return true;
}
}  // namespace detail

/// The entries of E's table, in enumerator order.
template <class E>
constexpr const auto& enum_entries() noexcept {
  static_assert(std::is_enum_v<E>);
  static_assert(detail::is_dense_table<E>(), "an EnumTable lists the enumerators 0, 1, 2, ... in order");
  return EnumTable<E>::entries;
}

/// The table's name of `value` ("?" for a value outside the enumeration).
template <class E>
constexpr const char* enum_name(E value) noexcept {
  const auto i = static_cast<std::size_t>(value);
  return i < kEnumCount<E> ? enum_entries<E>()[i].name : "?";
}

/// The help line of `value` ("" for a value outside the enumeration).
template <class E>
constexpr const char* enum_help(E value) noexcept {
  const auto i = static_cast<std::size_t>(value);
  return i < kEnumCount<E> ? enum_entries<E>()[i].help : "";
}

/// The enumerator named `name`; nullopt for any other text.
template <class E>
constexpr std::optional<E> parse_enum(std::string_view name) noexcept {
  for (const EnumEntry<E>& e : enum_entries<E>())
    if (name == e.name) return e.value;
  return std::nullopt;
}

/// Every enumerator of E, in order.
template <class E>
constexpr std::array<E, kEnumCount<E>> enum_values() noexcept {
  std::array<E, kEnumCount<E>> out{};
  for (std::size_t i = 0; i < kEnumCount<E>; ++i) out[i] = enum_entries<E>()[i].value;
  return out;
}

}  // namespace dualpose
