#pragma once
// The channels every dualposed Foxglove server offers, all JSON with a JSON Schema:
//   <prefix>pose/<form>        one per parameterization of docs/protocol.md §JSON forms (json/pose_json.hpp),
//   <prefix>pose/rodrigues/<n> the rodrigues form, one channel per order of dds.rodrigues_orders,
//   <prefix>tf                 foxglove.FrameTransforms, world_frame -> body (Foxglove's 3D panel),
//   <prefix>status             the numbers of <prefix>status plus the server's own counters.
// A pose message is the line `dualpose integrate --to <form>` prints for the same sample, plus
// "timestamp" ({sec, nsec}: the stamp, exact in a JavaScript number where stamp_ns is not).
#include "foxglove/channel.hpp"

#include <memory>
#include <string>
#include <vector>

namespace dualpose::service::foxglove {

struct JsonChannelOptions {
  std::string prefix = "dualpose/";
  std::vector<int> rodrigues_orders{1, 2};
  std::string world_frame = "world";  ///< parent_frame_id of every transform
};

std::vector<std::unique_ptr<Channel>> json_channels(const JsonChannelOptions& options);

/// The JSON Schema of foxglove.FrameTransforms (foxglove/schemas, MIT: schemas/LICENSE).
const std::string& frame_transforms_schema();

}  // namespace dualpose::service::foxglove
