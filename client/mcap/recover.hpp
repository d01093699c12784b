#pragma once
/// @file mcap/recover.hpp
/// Rescue of a file whose writer never finished it (killed, power cut, disk full): every schema,
/// channel and message of every chunk the file holds whole is written to a new, complete and
/// indexed file (`dualpose record --recover BROKEN OUT`).
#include <cstdint>
#include <memory>
#include <string>

#include "mcap/scan.hpp"
#include "mcap/sink.hpp"
#include "mcap/source.hpp"
#include "mcap/writer.hpp"

namespace dualpose::mcap {

struct RecoverReport {
  ScanReport scan;             ///< where the broken file ends and why
  std::uint64_t messages = 0;  ///< written to the new file
  std::uint64_t channels = 0;
};

/// Reads `broken` with a recovering scan and writes what it holds to `out` (the broken file's
/// profile; `options`' compression and chunk size). Throws FormatError when `broken` is not an
/// MCAP file at all (or a record outside the chunks is malformed), std::system_error on I/O.
RecoverReport recover(const Source& broken, Sink& out, WriterOptions options);
/// The same, file to file.
RecoverReport recover(const std::string& broken, const std::string& out, WriterOptions options);

}  // namespace dualpose::mcap
