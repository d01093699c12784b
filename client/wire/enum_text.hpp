#pragma once
/// @file wire/enum_text.hpp
/// The texts made from an enumeration's table (dualpose/enum_names.hpp) for messages, --help and
/// the lists of allowed values of flags and configuration keys.

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "dualpose/enum_names.hpp"

namespace dualpose::wire {

/// Every name of E, in order ("cayley-rk4", "cayley-exact", ...), e.g. for CLI::IsMember.
template <class E>
std::vector<std::string> enum_name_list() {
  std::vector<std::string> names;
  for (const EnumEntry<E>& e : enum_entries<E>()) names.emplace_back(e.name);
  return names;
}

/// Each name of E with its enumerator, e.g. for CLI::CheckedTransformer (a flag parsed into E).
template <class E>
std::map<std::string, E> enum_name_map() {
  std::map<std::string, E> names;
  for (const EnumEntry<E>& e : enum_entries<E>()) names.emplace(e.name, e.value);
  return names;
}

/// The names joined by `separator`: "forward, backward, linear, cubic".
template <class E>
std::string joined_enum_names(std::string_view separator = ", ") {
  std::string out;
  for (const EnumEntry<E>& e : enum_entries<E>()) {
    if (!out.empty()) out += separator;
    out += e.name;
  }
  return out;
}

/// Each name with its help, for --help: "reset (restart the hold ...) | hold (integrate ...)".
template <class E>
std::string enum_help_text(std::string_view separator = " | ") {
  std::string out;
  for (const EnumEntry<E>& e : enum_entries<E>()) {
    if (!out.empty()) out += separator;
    out += e.name;
    out += " (";
    out += e.help;
    out += ')';
  }
  return out;
}

}  // namespace dualpose::wire
