#include "foxglove/foxglove_assets.hpp"

#include <stdexcept>
#include <string>

namespace dualpose::service::foxglove {

const Asset* find_asset(std::string_view path) noexcept {
  for (const Asset& a : assets())
    if (a.path == path) return &a;
  return nullptr;
}

std::string_view asset_text(std::string_view path) {
  if (const Asset* a = find_asset(path)) return a->data;
  throw std::logic_error("foxglove: no compiled-in file " + std::string(path));
}

}  // namespace dualpose::service::foxglove
