// dualpose mcap info FILE
//
// What is in an MCAP file, as `mcap info` (the mcap CLI) prints it: library and profile, message
// count, duration and time range, compression per kind, chunk sizes, and each channel with its
// message count, rate and schema. A file without a summary is scanned (every CRC checked).
#include <algorithm>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "mcap/reader.hpp"

namespace dualpose::cli {

namespace {

std::string human_bytes(std::uint64_t bytes) {
  static const char* const kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  std::size_t unit = 0;
  while (v >= 1024.0 && unit + 1 < std::size(kUnits)) v /= 1024.0, ++unit;
  char text[32];
  std::snprintf(text, sizeof text, unit == 0 ? "%.0f %s" : "%.2f %s", v, kUnits[unit]);
  return text;
}

std::string duration_text(std::uint64_t ns) {
  char text[48];
  if (ns < 1000000000ull)
    std::snprintf(text, sizeof text, "%.3fms", static_cast<double>(ns) * 1e-6);
  else
    std::snprintf(text, sizeof text, "%.9fs", static_cast<double>(ns) * 1e-9);
  return text;
}

/// "2025-12-22T07:00:00.123456789Z (1766386800.123456789)".
std::string time_text(std::uint64_t ns) {
  const auto seconds = static_cast<std::time_t>(ns / 1000000000ull);
  const auto fraction = static_cast<unsigned long long>(ns % 1000000000ull);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%S", &utc);
  char text[96];
  std::snprintf(text, sizeof text, "%s.%09lluZ (%lld.%09llu)", date, fraction, static_cast<long long>(seconds),
                fraction);
  return text;
}

void run_info(const std::string& path) {
  mcap::Reader reader(path);
  reader.complete_from_scan();
  const mcap::Statistics& st = *reader.statistics();
  std::printf("library:     %s\n", reader.header().library.c_str());
  std::printf("profile:     %s\n", reader.header().profile.c_str());
  std::printf("messages:    %" PRIu64 "\n", st.message_count);
  const std::uint64_t span = st.message_end_time - st.message_start_time;
  const double seconds = static_cast<double>(span) * 1e-9;
  if (st.message_count > 0) {
    std::printf("duration:    %s\n", duration_text(span).c_str());
    std::printf("start:       %s\n", time_text(st.message_start_time).c_str());
    std::printf("end:         %s\n", time_text(st.message_end_time).c_str());
  }
  if (!reader.chunk_indexes().empty()) {
    struct Totals {
      std::size_t chunks = 0;
      std::uint64_t compressed = 0, uncompressed = 0;
    };
    std::map<std::string, Totals> by;
    std::uint64_t max_compressed = 0, max_uncompressed = 0;
    for (const mcap::ChunkIndex& c : reader.chunk_indexes()) {
      Totals& t = by[c.compression.empty() ? "none" : c.compression];
      ++t.chunks, t.compressed += c.compressed_size, t.uncompressed += c.uncompressed_size;
      max_compressed = std::max(max_compressed, c.compressed_size);
      max_uncompressed = std::max(max_uncompressed, c.uncompressed_size);
    }
    std::printf("compression:\n");
    for (const auto& [name, t] : by) {
      const double saved =
          t.uncompressed == 0 ? 0.0
                              : 100.0 * (1.0 - static_cast<double>(t.compressed) / static_cast<double>(t.uncompressed));
      std::printf("\t%s: [%zu/%zu chunks] [%s/%s (%.2f%%)]", name.c_str(), t.chunks, reader.chunk_indexes().size(),
                  human_bytes(t.uncompressed).c_str(), human_bytes(t.compressed).c_str(), saved);
      if (seconds > 0)
        std::printf(" [%s/s]",
                    human_bytes(static_cast<std::uint64_t>(static_cast<double>(t.compressed) / seconds)).c_str());
      std::printf("\n");
    }
    std::printf("chunks:\n\tmax uncompressed size: %s\n\tmax compressed size: %s\n",
                human_bytes(max_uncompressed).c_str(), human_bytes(max_compressed).c_str());
  }
  std::printf("channels:\n");
  std::size_t topic_width = 0;
  for (const auto& [id, c] : reader.channels()) topic_width = std::max(topic_width, c.topic.size());
  for (const auto& [id, c] : reader.channels()) {
    const auto it = st.channel_message_counts.find(id);
    const std::uint64_t count = it == st.channel_message_counts.end() ? 0 : it->second;
    std::string schema = "<no schema>";
    if (c.schema_id != 0) {
      const mcap::Schema& s = reader.schemas().at(c.schema_id);
      schema = s.name + " [" + s.encoding + "]";
    }
    std::printf("\t(%u) %-*s %8" PRIu64 " msgs", static_cast<unsigned>(id), static_cast<int>(topic_width),
                c.topic.c_str(), count);
    if (count > 1 && seconds > 0) std::printf(" (%.2fHz)", static_cast<double>(count) / seconds);
    std::printf(" : %s  %s\n", schema.c_str(), c.message_encoding.c_str());
  }
  std::printf("channels:    %zu\n", reader.channels().size());
  std::printf("attachments: %u\n", st.attachment_count);
  std::printf("metadata:    %u\n", st.metadata_count);
}

}  // namespace

void register_mcap(CLI::App& app) {
  CLI::App* mcap = app.add_subcommand("mcap", "MCAP files (docs/mcap.md)");
  mcap->require_subcommand(1);
  auto path = std::make_shared<std::string>();
  CLI::App* info = mcap->add_subcommand("info", "Channels, message counts, time range and compression of an MCAP file");
  info->add_option("FILE", *path, "The file")->required()->check(CLI::ExistingFile);
  info->callback([path] { run_info(*path); });
}

}  // namespace dualpose::cli
