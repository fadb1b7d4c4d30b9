#include "pomnet/view/protocol.hpp"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace pomnet::view {
namespace {

namespace pb = google::protobuf;

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

Result<pb::Struct> parse_object(std::string_view text) {
  pb::Struct s;
  const auto status = pb::util::JsonStringToMessage(std::string(text), &s);
  if (!status.ok()) return Status::error("not a JSON object: " + std::string(status.message()));
  return s;
}

const pb::Value* field(const pb::Struct& s, const std::string& name) {
  const auto it = s.fields().find(name);
  return it == s.fields().end() ? nullptr : &it->second;
}

std::string string_field(const pb::Struct& s, const std::string& name) {
  const pb::Value* v = field(s, name);
  return v && v->kind_case() == pb::Value::kStringValue ? v->string_value() : std::string();
}

// A JSON number that is a uint32.
bool as_u32(const pb::Value* v, std::uint32_t& out) {
  if (!v || v->kind_case() != pb::Value::kNumberValue) return false;
  const double d = v->number_value();
  if (!(d >= 0) || d > std::numeric_limits<std::uint32_t>::max() || std::floor(d) != d)
    return false;
  out = static_cast<std::uint32_t>(d);
  return true;
}

void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint64_t get_le(std::string_view in, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

}  // namespace

std::string json_string(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('"');
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out.push_back(ch);
        }
    }
  }
  out.push_back('"');
  return out;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t n = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16 |
                            static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1]))
                                << 8 |
                            static_cast<unsigned char>(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kAlphabet[(n >> (6 * k)) & 63]);
  }
  if (i < bytes.size()) {
    std::uint32_t n = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size())
      n |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

Result<std::string> base64_decode(std::string_view text) {
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    const char* p = std::char_traits<char>::find(kAlphabet, 64, c);
    if (!p) return Status::error("base64: unexpected character");
    acc = (acc << 6) | static_cast<std::uint32_t>(p - kAlphabet);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

std::string server_info_json(std::string_view name, std::string_view session_id) {
  return "{\"op\":\"serverInfo\",\"name\":" + json_string(name) +
         ",\"capabilities\":[],\"supportedEncodings\":[],\"metadata\":{},\"sessionId\":" +
         json_string(session_id) + "}";
}

std::string advertise_json(const std::vector<Channel>& channels) {
  std::string out = "{\"op\":\"advertise\",\"channels\":[";
  bool first = true;
  for (const auto& c : channels) {
    if (!first) out += ',';
    first = false;
    out += "{\"id\":" + std::to_string(c.id) + ",\"topic\":" + json_string(c.topic) +
           ",\"encoding\":" + json_string(c.encoding) +
           ",\"schemaName\":" + json_string(c.schema_name) +
           ",\"schema\":" + json_string(c.schema) +
           ",\"schemaEncoding\":" + json_string(c.schema_encoding) + "}";
  }
  return out + "]}";
}

std::string status_json(int level, std::string_view message) {
  return "{\"op\":\"status\",\"level\":" + std::to_string(level) +
         ",\"message\":" + json_string(message) + "}";
}

std::string message_frame(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                          std::string_view payload) {
  std::string out;
  out.reserve(kMessageDataHeader + payload.size());
  out.push_back(static_cast<char>(kMessageDataOpcode));
  put_le(out, subscription_id, 4);
  put_le(out, log_time_ns, 8);
  out.append(payload);
  return out;
}

Result<ClientOp> parse_client_message(std::string_view text) {
  auto parsed = parse_object(text);
  if (!parsed.ok()) return parsed.status();
  const pb::Struct& s = *parsed;
  ClientOp op;
  op.op = string_field(s, "op");
  if (op.op == "subscribe") {
    op.kind = ClientOp::Kind::kSubscribe;
    const pb::Value* subs = field(s, "subscriptions");
    if (!subs || subs->kind_case() != pb::Value::kListValue)
      return Status::error("subscribe: \"subscriptions\" must be an array");
    for (const auto& v : subs->list_value().values()) {
      std::uint32_t id = 0, channel = 0;
      if (v.kind_case() != pb::Value::kStructValue || !as_u32(field(v.struct_value(), "id"), id) ||
          !as_u32(field(v.struct_value(), "channelId"), channel))
        return Status::error("subscribe: each subscription needs integer \"id\" and \"channelId\"");
      op.subscribe.emplace_back(id, channel);
    }
  } else if (op.op == "unsubscribe") {
    op.kind = ClientOp::Kind::kUnsubscribe;
    const pb::Value* ids = field(s, "subscriptionIds");
    if (!ids || ids->kind_case() != pb::Value::kListValue)
      return Status::error("unsubscribe: \"subscriptionIds\" must be an array");
    for (const auto& v : ids->list_value().values()) {
      std::uint32_t id = 0;
      if (!as_u32(&v, id)) return Status::error("unsubscribe: subscription ids must be integers");
      op.unsubscribe.push_back(id);
    }
  }
  return op;
}

std::string subscribe_json(
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& subscriptions) {
  std::string out = "{\"op\":\"subscribe\",\"subscriptions\":[";
  bool first = true;
  for (const auto& [id, channel] : subscriptions) {
    if (!first) out += ',';
    first = false;
    out += "{\"id\":" + std::to_string(id) + ",\"channelId\":" + std::to_string(channel) + "}";
  }
  return out + "]}";
}

Result<std::vector<Channel>> parse_advertise(std::string_view text) {
  auto parsed = parse_object(text);
  if (!parsed.ok()) return parsed.status();
  if (string_field(*parsed, "op") != "advertise") return Status::error("not an advertise message");
  const pb::Value* list = field(*parsed, "channels");
  if (!list || list->kind_case() != pb::Value::kListValue)
    return Status::error("advertise: no channels array");
  std::vector<Channel> out;
  for (const auto& v : list->list_value().values()) {
    if (v.kind_case() != pb::Value::kStructValue)
      return Status::error("advertise: a channel is not an object");
    const auto& c = v.struct_value();
    Channel ch;
    if (!as_u32(field(c, "id"), ch.id))
      return Status::error("advertise: a channel without an integer id");
    ch.topic = string_field(c, "topic");
    ch.encoding = string_field(c, "encoding");
    ch.schema_name = string_field(c, "schemaName");
    ch.schema_encoding = string_field(c, "schemaEncoding");
    ch.schema = string_field(c, "schema");
    out.push_back(std::move(ch));
  }
  return out;
}

std::string op_of(std::string_view text) {
  auto parsed = parse_object(text);
  return parsed.ok() ? string_field(*parsed, "op") : std::string();
}

Result<MessageData> parse_message_frame(std::string_view frame) {
  if (frame.size() < kMessageDataHeader)
    return Status::error("message frame shorter than its header");
  if (static_cast<std::uint8_t>(frame[0]) != kMessageDataOpcode)
    return Status::error("not a message data frame");
  MessageData m;
  m.subscription_id = static_cast<std::uint32_t>(get_le(frame, 1, 4));
  m.log_time_ns = get_le(frame, 5, 8);
  m.payload = frame.substr(kMessageDataHeader);
  return m;
}

}  // namespace pomnet::view
