// Fuzzes the MCAP readers of client/mcap with a whole file in memory: the indexed reader (open and
// read every message), the strict linear scan, and recovery. Invariants: nothing but FormatError
// is thrown and nothing reads out of bounds (ASan) or allocates beyond what the bytes can justify
// (libFuzzer's malloc limit); the indexed reader hands messages out in log-time order; what
// recovery writes is a complete file the indexed reader opens, with every message it recovered.
#include <cstdint>
#include <memory>
#include <span>

#include "fuzz_support.hpp"
#include "mcap/reader.hpp"
#include "mcap/recover.hpp"
#include "mcap/scan.hpp"
#include "mcap/sink.hpp"
#include "mcap/source.hpp"

using namespace dualpose::mcap;

namespace {

void read_indexed(std::span<const std::uint8_t> bytes) {
  try {
    Reader reader(std::make_unique<MemorySource>(bytes));
    Timestamp last = 0;
    std::uint64_t n = 0;
    reader.read_messages({}, [&](const MessageView& m) {
      if (reader.indexed())
        FUZZ_CHECK(m.header.log_time >= last, "log time %llu after %llu",
                   static_cast<unsigned long long>(m.header.log_time), static_cast<unsigned long long>(last));
      last = m.header.log_time;
      FUZZ_CHECK(m.channel.id == m.header.channel_id, "message of channel %u handed out with channel %u",
                 m.header.channel_id, m.channel.id);
      return ++n < 100000;
    });
    reader.complete_from_scan();
  } catch (const FormatError&) {
  }
}

void scan_strict(std::span<const std::uint8_t> bytes) {
  struct None final : ScanVisitor {
  } none;
  try {
    const MemorySource source(bytes);
    (void)scan(source, none);
  } catch (const FormatError&) {
  }
}

void recover_into_memory(std::span<const std::uint8_t> bytes) {
  MemorySink out;
  RecoverReport report;
  try {
    const MemorySource source(bytes);
    report = recover(source, out, WriterOptions{});
  } catch (const FormatError&) {
    return;
  }
  try {
    Reader rescued(std::make_unique<MemorySource>(out.data()));
    std::uint64_t n = 0;
    rescued.read_messages({}, [&](const MessageView&) { return ++n, true; });
    FUZZ_CHECK(n == report.messages, "recovered %llu messages, the rescued file holds %llu",
               static_cast<unsigned long long>(report.messages), static_cast<unsigned long long>(n));
  } catch (const FormatError& e) {
    FUZZ_CHECK(false, "the rescued file does not read: %s", e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  read_indexed(bytes);
  scan_strict(bytes);
  recover_into_memory(bytes);
  return 0;
}
