#pragma once
// Simulated UWB readings, like a Ubisense system in a cluttered room.
//
// Per tag, readings come at rate_hz with a uniform jitter. Each reading is
// the tag's true position (the wearer's ground point at tag_height) plus
// white noise (noise_sigma per axis) plus a slowly varying bias (a
// first-order Gauss-Markov process, bias_sigma per axis, bias_time_constant),
// plus, during a multipath episode, a persistent offset of multipath_min..max
// metres in a random horizontal direction. Episodes start only while a metal
// box blocks the line of sight from the tag to at least one sensor. Readings
// are lost singly (loss_probability) and in dropouts (dropout_rate per
// reading, lasting dropout_min..max s). The reported standard error is
// (sigma_base + sigma_error_share * |true error|) * exp(N(0, sigma_log_spread)).
// Positions are reported in the RTLS frame: the inverse of the room's uwb
// transform (p_room = Rz(yaw) * scale * p_rtls + translation).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pomnet/sim/scene.hpp"

namespace pomnet::sim {

struct UwbReading {
  std::string tag;
  std::uint64_t tag_id = 0;
  TimeNs time_ns = 0;
  Eigen::Vector3d rtls{0, 0, 0};  // reported position, RTLS frame
  double sigma = 0;               // reported standard error, m
  // For tests and studies (not in the log): the truth and the error, room frame.
  Eigen::Vector3d truth{0, 0, 0};
  double error_2d = 0;
  bool multipath = false;
};

// All readings of the scene's duration, ordered by time (then tag).
std::vector<UwbReading> simulate_uwb(const Scene& scene);

// Room frame -> RTLS frame: the inverse of the room's uwb transform, which
// edge-uwb applies (edge_uwb::RoomFrame::to_room).
Eigen::Vector3d room_to_rtls(const config::Room& room, const Eigen::Vector3d& p);

// The 40-byte DIMENSION4-style location packet: protocol id 0xE298 (u16),
// message id 0x026B (u16), tag id (u64), flags (u32, 1 = valid), x, y, z,
// variance = sigma^2 (float32 each), time (u64 ns, UTC), all big-endian.
std::array<std::uint8_t, 40> encode_location_packet(const UwbReading& reading);

}  // namespace pomnet::sim
