#pragma once
// The Foxglove WebSocket protocol, subprotocol "foxglove.websocket.v1"
// (https://github.com/foxglove/ws-protocol, docs/spec.md), the parts pomnet
// view speaks, as pure functions: no sockets here (ws_server.hpp has them).
//
// Server -> client, text (JSON):
//   {"op":"serverInfo","name":...,"capabilities":[],"supportedEncodings":[],"metadata":{},"sessionId":...}
//   {"op":"advertise","channels":[{"id":1,"topic":...,"encoding":...,"schemaName":...,
//                                  "schema":...,"schemaEncoding":...}]}
//   {"op":"status","level":0|1|2,"message":...}
// Server -> client, binary: opcode 0x01 (message data), uint32 LE
//   subscription id, uint64 LE log time (ns), then the message payload.
// Client -> server, text (JSON):
//   {"op":"subscribe","subscriptions":[{"id":SUB,"channelId":CH},...]}
//   {"op":"unsubscribe","subscriptionIds":[SUB,...]}
// Schemas: protobuf ones are the base64 of a FileDescriptorSet; json ones a
// JSON Schema text ("jsonschema"); cdr ones the IDL text ("omgidl").

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::view {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;
inline constexpr std::size_t kMessageDataHeader = 1 + 4 + 8;

struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "protobuf", "json", "cdr"
  std::string schema_name;      // "foxglove.Grid", "pomnet::Detections", ...
  std::string schema_encoding;  // "protobuf", "jsonschema", "omgidl"
  std::string schema;           // as sent: base64 for protobuf, text otherwise
};

// A JSON string literal (quotes included) of UTF-8 text.
std::string json_string(std::string_view text);
// A JSON number for a double: finite values with 17 significant digits
// (round-trips), null for NaN and infinities.
std::string json_number(double v);

std::string base64_encode(std::string_view bytes);
// Empty Result error on a character outside the alphabet.
Result<std::string> base64_decode(std::string_view text);

std::string server_info_json(std::string_view name, std::string_view session_id);
std::string advertise_json(const std::vector<Channel>& channels);
// level: 0 info, 1 warning, 2 error.
std::string status_json(int level, std::string_view message);
// Opcode, subscription id, log time, payload.
std::string message_frame(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                          std::string_view payload);

struct ClientOp {
  enum class Kind { kSubscribe, kUnsubscribe, kOther };
  Kind kind = Kind::kOther;
  std::string op;                                                  // as sent
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscribe;  // (subscription id, channel id)
  std::vector<std::uint32_t> unsubscribe;                          // subscription ids
};
// A client's text message; an error for invalid JSON or a malformed
// subscribe/unsubscribe. Other ops come back as kOther.
Result<ClientOp> parse_client_message(std::string_view text);

// Client side (tests, bench): the JSON of a subscribe op, and the channels of
// an advertise (an error for another op).
std::string subscribe_json(
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& subscriptions);
Result<std::vector<Channel>> parse_advertise(std::string_view text);
// The "op" of a server text message, empty when it has none.
std::string op_of(std::string_view text);

struct MessageData {
  std::uint32_t subscription_id = 0;
  std::uint64_t log_time_ns = 0;
  std::string_view payload;  // into the frame
};
// An error for a frame that is not message data or is too short.
Result<MessageData> parse_message_frame(std::string_view frame);

}  // namespace pomnet::view
