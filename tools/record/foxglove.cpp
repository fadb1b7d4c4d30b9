#include "pomnet/record/foxglove.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <cstdio>
#include <cstring>
#include <set>
#include <vector>

#include "foxglove/Grid.pb.h"
#include "foxglove/SceneUpdate.pb.h"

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

std::string to_foxglove_scene_update(const pomnet::Detections& detections) {
  foxglove::SceneUpdate u;
  auto* del = u.add_deletions();
  set_time(del->mutable_timestamp(), detections.set_time_ns());
  del->set_type(foxglove::SceneEntityDeletion::ALL);
  int i = 0;
  for (const auto& d : detections.detections()) {
    auto* e = u.add_entities();
    set_time(e->mutable_timestamp(), detections.set_time_ns());
    e->set_frame_id(detections.room());
    e->set_id(detections.room() + "/" + std::to_string(i++));
    auto* tag = e->add_metadata();
    tag->set_key("tag");
    tag->set_value(d.tag());
    auto* prob = e->add_metadata();
    prob->set_key("probability");
    prob->set_value(std::to_string(d.probability()));
    auto* c = e->add_cylinders();
    c->mutable_pose()->mutable_position()->set_x(d.x());
    c->mutable_pose()->mutable_position()->set_y(d.y());
    c->mutable_pose()->mutable_position()->set_z(kPersonHeight / 2);
    identity(c->mutable_pose()->mutable_orientation());
    c->mutable_size()->set_x(kPersonWidth);
    c->mutable_size()->set_y(kPersonWidth);
    c->mutable_size()->set_z(kPersonHeight);
    c->set_bottom_scale(1);
    c->set_top_scale(1);
    auto* col = c->mutable_color();
    const bool tagged = !d.tag().empty();
    col->set_r(tagged ? 0.1 : 0.9);
    col->set_g(tagged ? 0.7 : 0.5);
    col->set_b(tagged ? 0.2 : 0.1);
    col->set_a(0.6);
    auto* t = e->add_texts();
    t->mutable_pose()->mutable_position()->set_x(d.x());
    t->mutable_pose()->mutable_position()->set_y(d.y());
    t->mutable_pose()->mutable_position()->set_z(kPersonHeight + 0.2);
    identity(t->mutable_pose()->mutable_orientation());
    t->set_billboard(true);
    t->set_font_size(14);
    t->set_scale_invariant(true);
    t->mutable_color()->set_r(1);
    t->mutable_color()->set_g(1);
    t->mutable_color()->set_b(1);
    t->mutable_color()->set_a(1);
    char p[32];
    std::snprintf(p, sizeof p, "p=%.2f", static_cast<double>(d.probability()));
    t->set_text(tagged ? d.tag() : std::string(p));
  }
  return u.SerializeAsString();
}

}  // namespace pomnet::record
