#include "mcap/format.hpp"

#include <cstdio>

namespace dualpose::mcap {

std::string opcode_name(std::uint8_t opcode) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::Header: return "Header";
    case Opcode::Footer: return "Footer";
    case Opcode::Schema: return "Schema";
    case Opcode::Channel: return "Channel";
    case Opcode::Message: return "Message";
    case Opcode::Chunk: return "Chunk";
    case Opcode::MessageIndex: return "Message Index";
    case Opcode::ChunkIndex: return "Chunk Index";
    case Opcode::Attachment: return "Attachment";
    case Opcode::AttachmentIndex: return "Attachment Index";
    case Opcode::Statistics: return "Statistics";
    case Opcode::Metadata: return "Metadata";
    case Opcode::MetadataIndex: return "Metadata Index";
    case Opcode::SummaryOffset: return "Summary Offset";
    case Opcode::DataEnd: return "Data End";
  }
  char text[24];
  std::snprintf(text, sizeof text, "opcode 0x%02x", opcode);
  return text;
}

const char* compression_field(Compression c) noexcept {
  switch (c) {
    case Compression::Zstd: return "zstd";
    case Compression::Lz4: return "lz4";
    case Compression::None: break;
  }
  return "";
}

const char* compression_name(Compression c) noexcept { return c == Compression::None ? "none" : compression_field(c); }

FormatError::FormatError(std::uint64_t offset, const std::string& what)
    : std::runtime_error("offset " + std::to_string(offset) + ": " + what), offset_(offset), detail_(what) {}

}  // namespace dualpose::mcap
