#include "recording/raw_dds.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace dualpose::recording {
namespace {

// ---- the carrier type: a serdata that holds bytes and nothing else --------------------------
// Only what dds_writecdr's conversion touches is used (ops->version, get_size, to_ser_ref,
// to_ser_unref, free); the rest is there so that nothing is a null pointer.

struct CarrierSerdata {
  ddsi_serdata c;
  std::size_t size;
  std::uint8_t* bytes;  // new[]: a plain pointer, so that the struct is standard-layout
};
static_assert(std::is_standard_layout_v<CarrierSerdata>, "Cyclone sees a CarrierSerdata as its first member");

CarrierSerdata* carrier(const ddsi_serdata* d) {
  return reinterpret_cast<CarrierSerdata*>(const_cast<ddsi_serdata*>(d));
}

std::uint32_t carrier_size(const ddsi_serdata* d) { return static_cast<std::uint32_t>(carrier(d)->size); }
void carrier_free(ddsi_serdata* d) {
  delete[] carrier(d)->bytes;
  delete carrier(d);
}
bool carrier_eqkey(const ddsi_serdata* a, const ddsi_serdata* b) { return a == b; }
void carrier_to_ser(const ddsi_serdata* d, std::size_t off, std::size_t sz, void* buf) {
  std::memcpy(buf, carrier(d)->bytes + off, sz);
}
ddsi_serdata* carrier_to_ser_ref(const ddsi_serdata* d, std::size_t off, std::size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = carrier(d)->bytes + off;
  ref->iov_len = static_cast<decltype(ref->iov_len)>(sz);
  return ddsi_serdata_ref(d);
}
void carrier_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }
std::size_t carrier_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, std::size_t size) {
  return static_cast<std::size_t>(std::snprintf(buf, size, "(recorded sample of %zu bytes)", carrier(d)->size));
}
void carrier_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof *buf); }
bool carrier_type_equal(const ddsi_sertype* a, const ddsi_sertype* b) { return a == b; }
std::uint32_t carrier_type_hash(const ddsi_sertype*) { return 0; }
void carrier_type_free(ddsi_sertype*) {}
void carrier_zero_samples(const ddsi_sertype*, void*, std::size_t) {}
void carrier_realloc_samples(void**, const ddsi_sertype*, void*, std::size_t, std::size_t) {}
void carrier_free_samples(const ddsi_sertype*, void**, std::size_t, dds_free_op_t) {}

struct CarrierType {
  ddsi_sertype_ops type_ops{};
  ddsi_serdata_ops data_ops{};
  ddsi_sertype type{};
  CarrierType() {
    type_ops.version = ddsi_sertype_v0;
    type_ops.free = carrier_type_free;
    type_ops.zero_samples = carrier_zero_samples;
    type_ops.realloc_samples = carrier_realloc_samples;
    type_ops.free_samples = carrier_free_samples;
    type_ops.equal = carrier_type_equal;
    type_ops.hash = carrier_type_hash;
    data_ops.eqkey = carrier_eqkey;
    data_ops.get_size = carrier_size;
    data_ops.to_ser = carrier_to_ser;
    data_ops.to_ser_ref = carrier_to_ser_ref;
    data_ops.to_ser_unref = carrier_to_ser_unref;
    data_ops.free = carrier_free;
    data_ops.print = carrier_print;
    data_ops.get_keyhash = carrier_keyhash;
    ddsi_sertype_init(&type, "dualpose::recording::carrier", &type_ops, &data_ops, false);
  }
};

/// One carrier type for the process (never registered with a domain, never freed).
const ddsi_sertype& carrier_type() {
  static const CarrierType* const t = new CarrierType();  // NOLINT: lives as long as the process
  return t->type;
}

ddsi_serdata* make_carrier(std::span<const std::uint8_t> cdr) {
  auto bytes = std::make_unique<std::uint8_t[]>(cdr.size());
  std::memcpy(bytes.get(), cdr.data(), cdr.size());
  auto* d = new CarrierSerdata{{}, cdr.size(), bytes.release()};
  ddsi_serdata_init(&d->c, &carrier_type(), SDK_DATA);
  return &d->c;
}

}  // namespace

RawReader::RawReader(const dds::Participant& participant, const TopicSpec& spec, const dds::Qos& qos, Callback callback,
                     Writers writers)
    : state_(std::make_unique<State>()),
      topic_(dds::detail::create_topic(participant, spec.descriptor, spec.dds_topic)),
      reader_((state_->callback = std::move(callback), state_->writers = writers,
               dds::detail::create_reader(participant, topic_, qos, &RawReader::on_data, state_.get()))) {}

namespace {
/// Whether the matched writer `writer` of `reader` is transient-local (remembered per writer).
bool transient_local_writer(dds_entity_t reader, dds_instance_handle_t writer,
                            std::map<dds_instance_handle_t, bool>& known) {
  if (const auto it = known.find(writer); it != known.end()) return it->second;
  bool transient_local = false;
  if (dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, writer)) {
    dds_durability_kind_t kind = DDS_DURABILITY_VOLATILE;
    transient_local = dds_qget_durability(e->qos, &kind) && kind != DDS_DURABILITY_VOLATILE;
    dds_builtintopic_free_endpoint(e);
  }
  known.emplace(writer, transient_local);
  return transient_local;
}
}  // namespace

void RawReader::on_data(dds_entity_t reader, void* arg) {
  auto* state = static_cast<State*>(arg);
  constexpr std::uint32_t kBatch = 32;
  std::array<ddsi_serdata*, kBatch> samples{};
  std::array<dds_sample_info_t, kBatch> infos{};
  for (;;) {
    const dds_return_t n = dds_takecdr(reader, samples.data(), kBatch, infos.data(), DDS_ANY_STATE);
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      ddsi_serdata* d = samples[static_cast<std::size_t>(i)];
      const dds_sample_info_t& info = infos[static_cast<std::size_t>(i)];
      bool take = info.valid_data;
      try {
        take = take && (state->writers == Writers::All ||
                        !transient_local_writer(reader, info.publication_handle, state->transient_local));
      } catch (...) {  // out of memory remembering a writer: the sample is kept
      }
      if (take) {
        ddsrt_iovec_t ref{};
        const std::uint32_t size = ddsi_serdata_size(d);
        ddsi_serdata* held = ddsi_serdata_to_ser_ref(d, 0, size, &ref);
        try {
          state->callback({static_cast<const std::uint8_t*>(ref.iov_base), static_cast<std::size_t>(ref.iov_len)},
                          info.source_timestamp);
        } catch (...) {
          state->errors.fetch_add(1, std::memory_order_relaxed);
        }
        ddsi_serdata_to_ser_unref(held, &ref);
      }
      ddsi_serdata_unref(d);
    }
    if (static_cast<std::uint32_t>(n) < kBatch) return;
  }
}

RawWriter::RawWriter(const dds::Participant& participant, const TopicSpec& spec)
    : state_(std::make_unique<dds::detail::MatchState>()),
      topic_(dds::detail::create_topic(participant, spec.descriptor, spec.dds_topic)),
      writer_(dds::detail::create_writer(participant, topic_, spec.writer_qos(), state_.get())) {}

void RawWriter::write(std::span<const std::uint8_t> cdr) {
  // dds_writecdr consumes the reference make_carrier holds, on every path.
  dds::check(dds_writecdr(writer_.get(), make_carrier(cdr)), "dds_writecdr (a recorded sample)");
}

}  // namespace dualpose::recording
