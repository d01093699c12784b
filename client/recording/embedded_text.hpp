#pragma once
/// @file recording/embedded_text.hpp
/// The repository's text files a recording carries as schemas, compiled into the library
/// (embed_text.cmake): idl/dualpose.idl, idl/ros2/msg/<pkg>/msg/<Name>.msg and
/// client/recording/schemas/FrameTransforms.json.
#include <span>
#include <string_view>

namespace dualpose::recording {

struct EmbeddedText {
  std::string_view path;  ///< relative to the repository's root
  std::string_view text;
};

std::span<const EmbeddedText> embedded_texts() noexcept;
/// The text of `path`; throws std::logic_error if it was not compiled in.
std::string_view embedded_text(std::string_view path);

}  // namespace dualpose::recording
