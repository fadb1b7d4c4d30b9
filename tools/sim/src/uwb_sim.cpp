#include "pomnet/sim/uwb_sim.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "pomnet/sim/rng.hpp"
#include "pomnet/sim/world.hpp"

namespace pomnet::sim {

Eigen::Vector3d room_to_rtls(const config::Room& room, const Eigen::Vector3d& p) {
  const auto& u = room.uwb();
  const double yaw = u.yaw_deg() * M_PI / 180.0;
  const Eigen::Vector3d q = p - Eigen::Vector3d(u.translation().x(), u.translation().y(), u.translation().z());
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double scale = u.scale() == 0 ? 1.0 : u.scale();
  return Eigen::Vector3d(c * q.x() + s * q.y(), -s * q.x() + c * q.y(), q.z()) / scale;
}

std::vector<UwbReading> simulate_uwb(const Scene& scene) {
  const auto& cfg = scene.uwb;
  std::vector<UwbReading> out;
  const double period = 1.0 / cfg.rate_hz();
  for (std::size_t w = 0; w < scene.people.size(); ++w) {
    const Walker& walker = scene.people[w];
    if (walker.tag.empty()) continue;
    const std::uint64_t tag_id = std::stoull(walker.tag);
    Rng rng = Rng(scene.seed).fork(2000 + tag_id);
    double t = rng.uniform(0.0, period);
    Eigen::Vector2d bias(rng.normal(0, cfg.bias_sigma()), rng.normal(0, cfg.bias_sigma()));
    double last_t = 0;
    double dropout_until = -1;
    bool episode = false;
    Eigen::Vector2d episode_offset(0, 0);
    while (t < scene.duration_s) {
      // Every random draw happens whether or not the reading is kept, so that
      // one setting does not shift the others' numbers.
      const double dt = t - last_t;
      last_t = t;
      const double a = std::exp(-dt / cfg.bias_time_constant());
      const double innov = cfg.bias_sigma() * std::sqrt(std::max(0.0, 1 - a * a));
      bias = a * bias + Eigen::Vector2d(rng.normal(0, innov), rng.normal(0, innov));
      const Eigen::Vector2d white(rng.normal(0, cfg.noise_sigma()), rng.normal(0, cfg.noise_sigma()));
      const double z_noise = rng.normal(0, cfg.noise_sigma());
      const bool lost = rng.bernoulli(cfg.loss_probability());
      const bool start_dropout = rng.bernoulli(cfg.dropout_rate());
      const double dropout_len = rng.uniform(cfg.dropout_min(), cfg.dropout_max());
      const bool start_episode = rng.bernoulli(cfg.multipath_probability());
      const bool end_episode = rng.bernoulli(cfg.multipath_end_probability());
      const double mp_len = rng.uniform(cfg.multipath_min(), cfg.multipath_max());
      const double mp_dir = rng.uniform(0.0, 2 * M_PI);
      const double sigma_spread = rng.normal(0, cfg.sigma_log_spread());
      const double next_jitter = rng.uniform(-0.5, 0.5) * cfg.rate_jitter();

      const WalkerState st = walker_state(walker, t);
      const Eigen::Vector3d truth(st.pos.x(), st.pos.y(), cfg.tag_height());
      bool blocked = false;
      for (const auto& sensor : scene.uwb_sensors) {
        for (const auto& s : scene.furniture) {
          if (s.metal && s.blocks(truth, sensor)) blocked = true;
        }
      }
      if (episode && (end_episode || !blocked)) episode = false;
      if (!episode && blocked && start_episode) {
        episode = true;
        episode_offset = mp_len * Eigen::Vector2d(std::cos(mp_dir), std::sin(mp_dir));
      }
      if (start_dropout && t >= dropout_until) dropout_until = t + dropout_len;
      const bool dropped = lost || t < dropout_until;
      if (!dropped) {
        Eigen::Vector2d err = bias + white;
        if (episode) err += episode_offset;
        UwbReading r;
        r.tag = walker.tag;
        r.tag_id = tag_id;
        r.time_ns = scene.start_time_ns + static_cast<TimeNs>(std::llround(t * 1e9));
        r.truth = truth;
        const Eigen::Vector3d reported(truth.x() + err.x(), truth.y() + err.y(), truth.z() + z_noise);
        r.rtls = room_to_rtls(scene.room, reported);
        r.error_2d = err.norm();
        r.multipath = episode;
        r.sigma = (cfg.sigma_base() + cfg.sigma_error_share() * r.error_2d) * std::exp(sigma_spread);
        out.push_back(std::move(r));
      }
      t += period * (1.0 + next_jitter);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const UwbReading& a, const UwbReading& b) {
    return a.time_ns < b.time_ns || (a.time_ns == b.time_ns && a.tag_id < b.tag_id);
  });
  return out;
}

namespace {
template <typename T>
void put_be(std::uint8_t* p, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    p[i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * (sizeof(T) - 1 - i)));
  }
}
void put_float(std::uint8_t* p, double v) { put_be(p, std::bit_cast<std::uint32_t>(static_cast<float>(v))); }
}  // namespace

std::array<std::uint8_t, 40> encode_location_packet(const UwbReading& r) {
  std::array<std::uint8_t, 40> b{};
  put_be<std::uint16_t>(b.data(), 0xE298);
  put_be<std::uint16_t>(b.data() + 2, 0x026B);
  put_be<std::uint64_t>(b.data() + 4, r.tag_id);
  put_be<std::uint32_t>(b.data() + 12, 1);
  put_float(b.data() + 16, r.rtls.x());
  put_float(b.data() + 20, r.rtls.y());
  put_float(b.data() + 24, r.rtls.z());
  put_float(b.data() + 28, r.sigma * r.sigma);
  put_be<std::uint64_t>(b.data() + 32, static_cast<std::uint64_t>(r.time_ns));
  return b;
}

}  // namespace pomnet::sim
