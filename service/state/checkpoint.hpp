#pragma once
// The checkpoint file (`dualposed --checkpoint FILE`, docs/state-and-recovery.md §Restart without
// loss): every body's state, written atomically (a temporary file beside it, fsync, rename, fsync
// of the directory), so that the file on disk is always one whole checkpoint, the last one or the
// one before.
//
// File format version 1 (docs/protocol.md §Checkpoint file), every number little-endian:
//
//   "DPCK"          4 bytes, the magic
//   version         u16 = kCheckpointVersion
//   reserved        u16 = 0
//   written         i64, wall-clock ns when it was written
//   bodies          u32
//   bodies times:   name length u8 (1..63), the name's bytes, record length u32, a state record
//                   ("DPBS", dualpose/state_codec.hpp)
//   checksum        u64, FNV-1a (64 bit) of every byte before it
//
// A missing file is a first start (no bodies). A file that is there but cannot be read back whole
// (truncated, another format, a checksum or a record that does not check) is an error: dualposed
// refuses to start rather than publish poses from the identity (docs/state-and-recovery.md).
#include "pipeline/registry.hpp"

#include <dualpose/body_timeline.hpp>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dualpose::service {

inline constexpr std::uint16_t kCheckpointVersion = 1;

/// A checkpoint file that exists but cannot be used; what() names the file and the problem.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The file's bytes for `bodies` (names of 1..63 bytes; throws std::invalid_argument otherwise).
std::vector<unsigned char> encode_checkpoint(const std::vector<NamedState>& bodies, std::int64_t written_ns);
/// The bodies of a checkpoint's bytes; `source` names it in the error. Throws CheckpointError.
std::vector<NamedState> decode_checkpoint(const unsigned char* data, std::size_t size, std::string_view source);

/// Writes `bytes` to `path` atomically: `path`.tmp, fsync, rename over `path`, fsync of the
/// directory. Throws std::system_error naming the step that failed (the old file is then intact).
void write_file_atomically(const std::string& path, const std::vector<unsigned char>& bytes);
/// The bodies of the checkpoint at `path`; nullopt if there is no file. Throws CheckpointError.
std::optional<std::vector<NamedState>> read_checkpoint(const std::string& path);

}  // namespace dualpose::service
