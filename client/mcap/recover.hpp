#pragma once
/// @file mcap/recover.hpp
/// Rescue of a file whose writer never finished it (killed, power cut, disk full): every schema,
/// channel and message of every chunk the file holds whole is written to a new, complete and
/// indexed file (`dualpose record --recover BROKEN OUT`).
#include <cstdint>
#include <string>

#include "mcap/scan.hpp"
#include "mcap/writer.hpp"

namespace dualpose::mcap {

struct RecoverReport {
  ScanReport scan;             ///< where the broken file ends and why
  std::uint64_t messages = 0;  ///< written to the new file
  std::uint64_t channels = 0;
};

/// Reads `broken` with a recovering scan and writes what it holds to `out` (the broken file's
/// profile; `options`' compression and chunk size). Throws when `broken` is not an MCAP file at
/// all, or on an I/O error.
RecoverReport recover(const std::string& broken, const std::string& out, WriterOptions options);

}  // namespace dualpose::mcap
