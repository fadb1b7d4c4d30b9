#include "pomnet/record/foxglove.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <cstdio>
#include <cstring>
#include <set>
#include <span>
#include <vector>

#include "foxglove/Grid.pb.h"
#include "foxglove/RawImage.pb.h"
#include "foxglove/SceneUpdate.pb.h"
#include "pomnet/rle.hpp"

namespace pomnet::record {
namespace {

void add_file(const google::protobuf::FileDescriptor* file, std::set<std::string>& seen,
              google::protobuf::FileDescriptorSet& set) {
  if (!seen.insert(file->name()).second) return;
  for (int i = 0; i < file->dependency_count(); ++i) add_file(file->dependency(i), seen, set);
  file->CopyTo(set.add_file());  // dependencies first, as protoc writes a set
}

std::string descriptor_set_of(const google::protobuf::Descriptor* d) {
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> seen;
  add_file(d->file(), seen, set);
  return set.SerializeAsString();
}

void set_time(google::protobuf::Timestamp* t, std::int64_t ns) {
  t->set_seconds(ns / 1'000'000'000);
  t->set_nanos(static_cast<std::int32_t>(ns % 1'000'000'000));
}

void identity(foxglove::Quaternion* q) { q->set_w(1); }

}  // namespace

std::string foxglove_descriptor_set(std::string_view schema_name) {
  if (schema_name == kGridSchemaName) return descriptor_set_of(foxglove::Grid::descriptor());
  if (schema_name == kSceneUpdateSchemaName) return descriptor_set_of(foxglove::SceneUpdate::descriptor());
  if (schema_name == kRawImageSchemaName) return descriptor_set_of(foxglove::RawImage::descriptor());
  return {};
}

std::string to_foxglove_grid(const pomnet::OccupancyMap& map) {
  foxglove::Grid g;
  set_time(g.mutable_timestamp(), map.set_time_ns());
  g.set_frame_id(map.room());
  auto* pose = g.mutable_pose();
  pose->mutable_position()->set_x(map.origin_x() - map.cell_size() / 2);
  pose->mutable_position()->set_y(map.origin_y() - map.cell_size() / 2);
  pose->mutable_position()->set_z(0);
  identity(pose->mutable_orientation());
  g.set_column_count(map.cells_x());
  g.mutable_cell_size()->set_x(map.cell_size());
  g.mutable_cell_size()->set_y(map.cell_size());
  g.set_cell_stride(4);
  g.set_row_stride(4 * map.cells_x());
  auto* f = g.add_fields();
  f->set_name("probability");
  f->set_offset(0);
  f->set_type(foxglove::PackedElementField::FLOAT32);
  const auto& p = map.probability();
  std::string data(p.size() * 4, '\0');
  for (std::size_t i = 0; i < p.size(); ++i) {  // little-endian float32, as Foxglove reads it
    std::uint32_t bits;
    std::memcpy(&bits, &p[i], 4);
    for (int b = 0; b < 4; ++b) data[i * 4 + static_cast<std::size_t>(b)] = static_cast<char>(bits >> (8 * b));
  }
  g.set_data(std::move(data));
  return g.SerializeAsString();
}

namespace {

struct Rgba {
  double r, g, b, a;
};

// A person standing at (x, y): a cylinder 1.8 m tall, 0.5 m wide, and a
// label above it.
void add_person(foxglove::SceneEntity* e, double x, double y, const Rgba& color, const std::string& label) {
  auto* c = e->add_cylinders();
  c->mutable_pose()->mutable_position()->set_x(x);
  c->mutable_pose()->mutable_position()->set_y(y);
  c->mutable_pose()->mutable_position()->set_z(kPersonHeight / 2);
  identity(c->mutable_pose()->mutable_orientation());
  c->mutable_size()->set_x(kPersonWidth);
  c->mutable_size()->set_y(kPersonWidth);
  c->mutable_size()->set_z(kPersonHeight);
  c->set_bottom_scale(1);
  c->set_top_scale(1);
  auto* col = c->mutable_color();
  col->set_r(color.r);
  col->set_g(color.g);
  col->set_b(color.b);
  col->set_a(color.a);
  auto* t = e->add_texts();
  t->mutable_pose()->mutable_position()->set_x(x);
  t->mutable_pose()->mutable_position()->set_y(y);
  t->mutable_pose()->mutable_position()->set_z(kPersonHeight + 0.2);
  identity(t->mutable_pose()->mutable_orientation());
  t->set_billboard(true);
  t->set_font_size(14);
  t->set_scale_invariant(true);
  t->mutable_color()->set_r(1);
  t->mutable_color()->set_g(1);
  t->mutable_color()->set_b(1);
  t->mutable_color()->set_a(1);
  t->set_text(label);
}

void add_metadata(foxglove::SceneEntity* e, const std::string& key, const std::string& value) {
  auto* kv = e->add_metadata();
  kv->set_key(key);
  kv->set_value(value);
}

// SceneUpdate starting with a deletion of every earlier entity.
foxglove::SceneUpdate replacing_update(std::int64_t time_ns) {
  foxglove::SceneUpdate u;
  auto* del = u.add_deletions();
  set_time(del->mutable_timestamp(), time_ns);
  del->set_type(foxglove::SceneEntityDeletion::ALL);
  return u;
}

}  // namespace

std::string to_foxglove_scene_update(const pomnet::Detections& detections) {
  foxglove::SceneUpdate u = replacing_update(detections.set_time_ns());
  int i = 0;
  for (const auto& d : detections.detections()) {
    auto* e = u.add_entities();
    set_time(e->mutable_timestamp(), detections.set_time_ns());
    e->set_frame_id(detections.room());
    e->set_id(detections.room() + "/" + std::to_string(i++));
    add_metadata(e, "tag", d.tag());
    add_metadata(e, "probability", std::to_string(d.probability()));
    const bool tagged = !d.tag().empty();
    char p[32];
    std::snprintf(p, sizeof p, "p=%.2f", static_cast<double>(d.probability()));
    add_person(e, d.x(), d.y(), tagged ? Rgba{0.1, 0.7, 0.2, 0.6} : Rgba{0.9, 0.5, 0.1, 0.6},
               tagged ? d.tag() : std::string(p));
  }
  return u.SerializeAsString();
}

std::string to_foxglove_scene_update(const pomnet::Tracks& tracks) {
  foxglove::SceneUpdate u = replacing_update(tracks.set_time_ns());
  for (const auto& t : tracks.tracks()) {
    auto* e = u.add_entities();
    set_time(e->mutable_timestamp(), tracks.set_time_ns());
    e->set_frame_id(tracks.room());
    const std::string id = std::to_string(t.id());
    e->set_id(tracks.room() + "/track/" + id);
    add_metadata(e, "track", id);
    add_metadata(e, "tag", t.tag());
    add_metadata(e, "person", t.person());
    add_metadata(e, "state", std::to_string(static_cast<int>(t.state())));
    // confirmed: blue; tentative: grey; lost: faint red
    const Rgba color = t.state() == 1 ? Rgba{0.2, 0.4, 0.95, 0.6}
                       : t.state() == 0 ? Rgba{0.6, 0.6, 0.6, 0.4}
                                        : Rgba{0.9, 0.2, 0.2, 0.3};
    add_person(e, t.x(), t.y(), color, (t.tag().empty() ? std::string() : t.tag() + " ") + "#" + id);
  }
  return u.SerializeAsString();
}

std::string to_foxglove_raw_image(const pomnet::Silhouette& silhouette) {
  const int w = silhouette.width();
  const int h = silhouette.height();
  std::string pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), '\0');
  const auto& mask = silhouette.mask();
  const Status s = rle::decode_mask(std::span<const std::uint8_t>(mask.data(), mask.size()), w, h,
                                    reinterpret_cast<std::uint8_t*>(pixels.data()), w, 255);
  if (!s.ok()) return {};
  foxglove::RawImage img;
  set_time(img.mutable_timestamp(), silhouette.capture_time_ns());
  img.set_frame_id(silhouette.room() + "/" + silhouette.camera());
  img.set_width(static_cast<std::uint32_t>(w));
  img.set_height(static_cast<std::uint32_t>(h));
  img.set_encoding("mono8");
  img.set_step(static_cast<std::uint32_t>(w));
  img.set_data(std::move(pixels));
  return img.SerializeAsString();
}

}  // namespace pomnet::record
