// The MCAP conformance inputs of foxglove/mcap (tests/data/mcap/conformance, README there): the
// linear scan sees every record each file's JSON lists, in its order, field for field; the
// indexed reader gives the messages of each indexed file in log-time order, as upstream's
// indexed-reader runners expect.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mcap/reader.hpp"
#include "mcap/scan.hpp"
#include "mcap/source.hpp"

namespace dualpose::mcap {
namespace {

using nlohmann::json;

std::string text(std::uint64_t v) { return std::to_string(v); }
json bytes_json(std::span<const std::uint8_t> b) {
  json out = json::array();
  for (std::uint8_t x : b) out.push_back(text(x));
  return out;
}
json bytes_json(const std::string& s) {
  return bytes_json(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
}
json string_map(const std::map<std::string, std::string>& m) {
  json out = json::object();
  for (const auto& [k, v] : m) out[k] = v;
  return out;
}
json count_map(const std::map<std::uint16_t, std::uint64_t>& m) {
  json out = json::object();
  for (const auto& [k, v] : m) out[text(k)] = text(v);
  return out;
}
/// Upstream's serializable form: {"type": T, "fields": [[name, value], ...]}, names sorted.
json record(const std::string& type, std::map<std::string, json> fields) {
  json out{{"type", type}, {"fields", json::array()}};
  for (auto& [name, value] : fields) out["fields"].push_back(json::array({name, std::move(value)}));
  return out;
}

json schema_json(const Schema& s) {
  return record("Schema",
                {{"data", bytes_json(s.data)}, {"encoding", s.encoding}, {"id", text(s.id)}, {"name", s.name}});
}
json channel_json(const Channel& c) {
  return record("Channel", {{"id", text(c.id)},
                            {"message_encoding", c.message_encoding},
                            {"metadata", string_map(c.metadata)},
                            {"schema_id", text(c.schema_id)},
                            {"topic", c.topic}});
}
json message_json(const MessageHeader& h, std::span<const std::uint8_t> data) {
  return record("Message", {{"channel_id", text(h.channel_id)},
                            {"data", bytes_json(data)},
                            {"log_time", text(h.log_time)},
                            {"publish_time", text(h.publish_time)},
                            {"sequence", text(h.sequence)}});
}

/// Every record the scan reports, in upstream's form.
struct Render final : ScanVisitor {
  json records = json::array();
  void header(const Header& h) override {
    records.push_back(record("Header", {{"library", h.library}, {"profile", h.profile}}));
  }
  void schema(const Schema& s) override { records.push_back(schema_json(s)); }
  void channel(const Channel& c) override { records.push_back(channel_json(c)); }
  void message(const MessageView& m) override { records.push_back(message_json(m.header, m.data)); }
  void attachment(const Attachment& a) override {
    records.push_back(record("Attachment", {{"create_time", text(a.create_time)},
                                            {"data", bytes_json(a.data)},
                                            {"log_time", text(a.log_time)},
                                            {"media_type", a.media_type},
                                            {"name", a.name}}));
  }
  void metadata(const Metadata& m) override {
    records.push_back(record("Metadata", {{"metadata", string_map(m.metadata)}, {"name", m.name}}));
  }
  void data_end(std::uint32_t crc) override { records.push_back(record("DataEnd", {{"data_section_crc", text(crc)}})); }
  void statistics(const Statistics& s) override {
    records.push_back(record("Statistics", {{"attachment_count", text(s.attachment_count)},
                                            {"channel_count", text(s.channel_count)},
                                            {"channel_message_counts", count_map(s.channel_message_counts)},
                                            {"chunk_count", text(s.chunk_count)},
                                            {"message_count", text(s.message_count)},
                                            {"message_end_time", text(s.message_end_time)},
                                            {"message_start_time", text(s.message_start_time)},
                                            {"metadata_count", text(s.metadata_count)},
                                            {"schema_count", text(s.schema_count)}}));
  }
  void chunk_index(const ChunkIndex& c) override {
    records.push_back(record("ChunkIndex", {{"chunk_length", text(c.chunk_length)},
                                            {"chunk_start_offset", text(c.chunk_start_offset)},
                                            {"compressed_size", text(c.compressed_size)},
                                            {"compression", c.compression},
                                            {"message_end_time", text(c.message_end_time)},
                                            {"message_index_length", text(c.message_index_length)},
                                            {"message_index_offsets", count_map(c.message_index_offsets)},
                                            {"message_start_time", text(c.message_start_time)},
                                            {"uncompressed_size", text(c.uncompressed_size)}}));
  }
  void attachment_index(const AttachmentIndex& a) override {
    records.push_back(record("AttachmentIndex", {{"create_time", text(a.create_time)},
                                                 {"data_size", text(a.data_size)},
                                                 {"length", text(a.length)},
                                                 {"log_time", text(a.log_time)},
                                                 {"media_type", a.media_type},
                                                 {"name", a.name},
                                                 {"offset", text(a.offset)}}));
  }
  void metadata_index(const MetadataIndex& m) override {
    records.push_back(
        record("MetadataIndex", {{"length", text(m.length)}, {"name", m.name}, {"offset", text(m.offset)}}));
  }
  void summary_offset(const SummaryOffset& o) override {
    records.push_back(record("SummaryOffset", {{"group_length", text(o.group_length)},
                                               {"group_opcode", text(o.group_opcode)},
                                               {"group_start", text(o.group_start)}}));
  }
  void footer(const Footer& f) override {
    records.push_back(record("Footer", {{"summary_crc", text(f.summary_crc)},
                                        {"summary_offset_start", text(f.summary_offset_start)},
                                        {"summary_start", text(f.summary_start)}}));
  }
};

std::vector<std::filesystem::path> inputs() {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(DUALPOSE_CONFORMANCE_DIR))
    if (e.path().extension() == ".mcap") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

json expected_of(const std::filesystem::path& mcap) {
  std::ifstream in(std::filesystem::path(mcap).replace_extension(".json"));
  return json::parse(in);
}

TEST(Conformance, TheInputsAreThere) { EXPECT_GE(inputs().size(), 17u); }

TEST(Conformance, AStrictScanSeesEveryRecordOfEveryInput) {
  for (const auto& path : inputs()) {
    SCOPED_TRACE(path.filename().string());
    const FileSource source(path.string());
    Render render;
    const ScanReport report = scan(source, render);
    EXPECT_TRUE(report.complete);
    const json expected = expected_of(path).at("records");
    ASSERT_EQ(render.records.size(), expected.size()) << render.records.dump(1);
    for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(render.records[i], expected[i]) << "record " << i;
  }
}

TEST(Conformance, TheIndexedReaderGivesMessagesInLogTimeOrder) {
  int indexed = 0;
  for (const auto& path : inputs()) {
    SCOPED_TRACE(path.filename().string());
    Reader reader(path.string());
    reader.complete_from_scan();
    json expected_messages = json::array();
    std::vector<std::pair<std::uint64_t, json>> timed;
    const json expected = expected_of(path);  // kept: a range-for over a temporary's member dangles
    for (const json& r : expected.at("records"))
      if (r.at("type") == "Message")
        for (const json& f : r.at("fields"))
          if (f[0] == "log_time") timed.emplace_back(std::stoull(f[1].get<std::string>()), r);
    std::stable_sort(timed.begin(), timed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [t, r] : timed) expected_messages.push_back(r);
    json got = json::array();
    reader.read_messages({}, [&](const MessageView& m) {
      got.push_back(message_json(m.header, m.data));
      return true;
    });
    if (reader.indexed()) {
      ++indexed;
      EXPECT_EQ(got, expected_messages);
    } else {  // a linear read: file order
      EXPECT_EQ(got.size(), expected_messages.size());
    }
    EXPECT_EQ(reader.statistics()->message_count, timed.size());
  }
  EXPECT_GE(indexed, 3);
}

}  // namespace
}  // namespace dualpose::mcap
