#include "mcap/recover.hpp"

#include <memory>
#include <set>

namespace dualpose::mcap {

namespace {
/// A sink that writes to another one it does not own (the caller's).
class Forward final : public Sink {
 public:
  explicit Forward(Sink& to) : to_(to) {}
  void write(std::span<const std::uint8_t> bytes) override { to_.write(bytes); }
  void sync() override { to_.sync(); }

 private:
  Sink& to_;
};
}  // namespace

RecoverReport recover(const Source& source, Sink& out, WriterOptions options) {
  // The header comes first: the new file is opened with the broken one's profile.
  struct Copy final : ScanVisitor {
    WriterOptions options;
    Sink* out = nullptr;
    std::unique_ptr<Writer> writer;
    std::set<std::uint16_t> schemas, channels;
    bool data = true;
    void header(const Header& h) override {
      if (writer) return;  // a second Header record: not the file's
      options.profile = h.profile;
      writer = std::make_unique<Writer>(std::make_unique<Forward>(*out), options);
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
  copy.out = &out;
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

RecoverReport recover(const std::string& broken, const std::string& out, WriterOptions options) {
  const FileSource source(broken);
  FileSink sink(out);
  return recover(source, sink, std::move(options));
}

}  // namespace dualpose::mcap
