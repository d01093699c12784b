#include "mcap/recover.hpp"

#include <memory>
#include <set>

#include "mcap/sink.hpp"
#include "mcap/source.hpp"

namespace dualpose::mcap {

RecoverReport recover(const std::string& broken, const std::string& out, WriterOptions options) {
  const FileSource source(broken);
  // The header comes first: the new file is opened with the broken one's profile.
  struct Copy final : ScanVisitor {
    WriterOptions options;
    std::string out;
    std::unique_ptr<Writer> writer;
    std::set<std::uint16_t> schemas, channels;
    bool data = true;
    void header(const Header& h) override {
      options.profile = h.profile;
      writer = std::make_unique<Writer>(std::make_unique<FileSink>(out), options);
    }
    void schema(const Schema& s) override {
      if (data && schemas.insert(s.id).second) writer->add_schema(s);
    }
    void channel(const Channel& c) override {
      if (data && channels.insert(c.id).second) writer->add_channel(c);
    }
    void message(const MessageView& m) override {
      if (data) writer->write(m.header, m.data);
    }
    void data_end(std::uint32_t) override { data = false; }
  } copy;
  copy.options = std::move(options);
  copy.out = out;
  RecoverReport report;
  ScanOptions scan_options;
  scan_options.recover = true;
  report.scan = scan(source, copy, scan_options);
  if (!copy.writer) throw FormatError(0, "no Header record: nothing to recover");
  copy.writer->close();
  report.messages = copy.writer->statistics().message_count;
  report.channels = copy.writer->channels().size();
  return report;
}

}  // namespace dualpose::mcap
