// pomnet RLE codec; the byte format is documented in pomnet/rle.hpp.
#include "pomnet/rle.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <limits>
#include <stdexcept>
#include <string>

namespace pomnet::rle {
namespace {

using Pos = std::int32_t;  // a column, 0..W (W itself is the row-end sentinel)

constexpr std::uint8_t kModePlain = 0x00;
constexpr std::uint8_t kModeRowRelative = 0x01;
constexpr int kMaxVertical = 3;
constexpr int kMaxGolombZeros = 31;
constexpr int kSentinels = 3;  // b2 may be looked up two past the last element

Status error_at(std::size_t offset, const std::string& what) {
  return Status::error("rle: " + what + " at byte offset " + std::to_string(offset));
}

// ---------------------------------------------------------------------------
// Transitions of one row of pixels (columns where the colour changes, the
// pixel left of column 0 counting as background).

// Foreground bits of n <= 64 pixels: bit i set when p[i] != 0.
std::uint64_t foreground_bits(const std::uint8_t* p, std::size_t n) {
  std::uint64_t m = 0;
  for (std::size_t i = 0; i < n; ++i) m |= static_cast<std::uint64_t>(p[i] != 0) << i;
  return m;
}

// The same for exactly 64 pixels, with SSE2 (the x86-64 baseline) when there.
std::uint64_t foreground_bits64(const std::uint8_t* p) {
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  const auto* q = reinterpret_cast<const __m128i*>(p);
  const __m128i a = _mm_loadu_si128(q);
  const __m128i b = _mm_loadu_si128(q + 1);
  const __m128i c = _mm_loadu_si128(q + 2);
  const __m128i d = _mm_loadu_si128(q + 3);
  // Uniform words (the common case) with one compare each.
  const __m128i any = _mm_or_si128(_mm_or_si128(a, b), _mm_or_si128(c, d));
  if (_mm_movemask_epi8(_mm_cmpeq_epi8(any, zero)) == 0xffff) return 0;
  const __m128i all = _mm_min_epu8(_mm_min_epu8(a, b), _mm_min_epu8(c, d));
  if (_mm_movemask_epi8(_mm_cmpeq_epi8(all, zero)) == 0) return ~std::uint64_t{0};
  std::uint64_t m = 0;
  for (int i = 0; i < 4; ++i) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * i));
    const auto zero_bytes = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, zero)));
    m |= static_cast<std::uint64_t>(~zero_bytes & 0xffffU) << (16 * i);
  }
  return m;
#else
  return foreground_bits(p, 64);
#endif
}

constexpr std::size_t kScanSlack = 8;  // entries written past the last transition

// Writes the row's transitions to dst and returns their count; dst must have
// room for w + kScanSlack entries (entries past the count are scratch).
// Works on 64-pixel words: the transitions are the bits where a pixel differs
// from its left neighbour. A word with up to 8 of them is stored with no
// data-dependent branch (8 stores, the unused ones overwritten later).
// Bits64 is the word scanner; always inlined so that it takes the target of
// the caller below.
template <std::uint64_t (*Bits64)(const std::uint8_t*)>
[[gnu::always_inline]] inline std::size_t row_transitions_with(const std::uint8_t* row,
                                                               std::size_t w, Pos* dst) {
  Pos* const first = dst;
  std::uint64_t carry = 0;  // the colour of the pixel left of this word
  for (std::size_t x = 0; x < w; x += 64) {
    const std::size_t n = std::min<std::size_t>(64, w - x);
    const std::uint64_t m = n == 64 ? Bits64(row + x) : foreground_bits(row + x, n);
    std::uint64_t changes = m ^ ((m << 1) | carry);
    if (n < 64) changes &= (std::uint64_t{1} << n) - 1;
    carry = m >> 63;
    if (changes == 0) continue;
    const auto count = static_cast<std::size_t>(std::popcount(changes));
    const auto base = static_cast<Pos>(x);
    for (std::size_t i = 0; i < kScanSlack; ++i) {
      dst[i] = base + static_cast<Pos>(std::countr_zero(changes));
      changes &= changes - 1;
    }
    for (std::size_t i = kScanSlack; i < count; ++i) {
      dst[i] = base + static_cast<Pos>(std::countr_zero(changes));
      changes &= changes - 1;
    }
    dst += count;
  }
  return static_cast<std::size_t>(dst - first);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define POMNET_RLE_AVX2 1
// 64 pixels in two compares; with POPCNT and TZCNT for the bit loop (the
// Debian baseline has neither, and std::popcount is then a library call).
__attribute__((target("avx2"))) inline std::uint64_t foreground_bits64_avx2(const std::uint8_t* p) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32));
  const auto zero_lo = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(lo, zero)));
  const auto zero_hi = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(hi, zero)));
  return ~((static_cast<std::uint64_t>(zero_hi) << 32) | zero_lo);
}

__attribute__((target("avx2,popcnt,bmi"))) std::size_t row_transitions_avx2(
    const std::uint8_t* row, std::size_t w, Pos* dst) {
  return row_transitions_with<foreground_bits64_avx2>(row, w, dst);
}
#endif

std::size_t row_transitions(const std::uint8_t* row, std::size_t w, Pos* dst) {
#if defined(POMNET_RLE_AVX2)
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt") &&
                           __builtin_cpu_supports("bmi");
  if (avx2) return row_transitions_avx2(row, w, dst);
#endif
  return row_transitions_with<foreground_bits64>(row, w, dst);
}

// Every row's transitions, flat: row y is positions[begin[y] .. begin[y] +
// count[y]), followed by kSentinels copies of W. Row -1 (the reference of row
// 0) is `blank`, just the sentinels.
struct MaskTransitions {
  std::vector<Pos> positions;  // entries [used, size) are spare room
  std::size_t used = 0;
  std::vector<std::size_t> begin;
  std::vector<std::size_t> count;
  std::vector<Pos> blank;
  const Pos* row(int y) const { return positions.data() + begin[static_cast<std::size_t>(y)]; }
  std::size_t row_count(int y) const { return count[static_cast<std::size_t>(y)]; }
};

// Fills t, reusing its storage: the encoder keeps one per thread, so that a
// camera's steady stream of frames allocates and clears nothing here.
void transitions_of(const std::uint8_t* pixels, int width, int height, std::ptrdiff_t stride,
                    MaskTransitions& t) {
  t.blank.assign(kSentinels, width);
  const auto rows = static_cast<std::size_t>(height);
  const auto w = static_cast<std::size_t>(width);
  t.begin.resize(rows);
  t.count.resize(rows);
  const std::size_t row_room = w + kSentinels + kScanSlack;
  if (t.positions.size() < row_room) t.positions.resize(std::max(rows * (kSentinels + 16), row_room));
  std::size_t used = 0;
  for (std::size_t y = 0; y < rows; ++y) {
    if (t.positions.size() < used + row_room) {
      t.positions.resize(std::max(2 * t.positions.size(), used + row_room));
    }
    Pos* dst = t.positions.data() + used;
    const std::size_t n =
        w == 0 ? 0 : row_transitions(pixels + static_cast<std::ptrdiff_t>(y) * stride, w, dst);
    std::fill(dst + n, dst + n + kSentinels, static_cast<Pos>(width));
    t.begin[y] = used;
    t.count[y] = n;
    used += n + kSentinels;
  }
  t.used = used;
}

// ---------------------------------------------------------------------------
// Encoders

void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}

std::size_t varint_size(std::uint64_t v) {
  return v < 0x80 ? 1 : static_cast<std::size_t>((std::bit_width(v) + 6) / 7);
}

// Calls run(length) for each mode-0 run, in order.
template <typename RunFn>
void for_each_plain_run(const MaskTransitions& t, int width, int height, RunFn&& run) {
  const auto w = static_cast<std::uint64_t>(width);
  const std::uint64_t total = w * static_cast<std::uint64_t>(height);
  std::uint64_t last_change = 0;
  bool colour = false;  // colour of the row-major stream just before the current pixel
  auto change_at = [&](std::uint64_t g) {
    run(g - last_change);
    last_change = g;
    colour = !colour;
  };
  if (width > 0) {
    for (int y = 0; y < height; ++y) {
      const std::uint64_t row_origin = static_cast<std::uint64_t>(y) * w;
      const Pos* p = t.row(y);
      const Pos* end = p + t.row_count(y);
      const bool starts_foreground = p < end && *p == 0;
      if (starts_foreground) ++p;
      // Row transitions are relative to a background pixel left of column 0; the
      // stream's colour at the row start is the previous row's last colour.
      if (colour != starts_foreground) change_at(row_origin);
      for (; p < end; ++p) change_at(row_origin + static_cast<std::uint64_t>(*p));
    }
  }
  run(total - last_change);
}

std::vector<std::uint8_t> encode_plain(const MaskTransitions& t, int width, int height) {
  std::vector<std::uint8_t> out;
  out.reserve(16 + t.used * 2);
  out.push_back(kModePlain);
  for_each_plain_run(t, width, height, [&](std::uint64_t n) { put_varint(out, n); });
  return out;
}

std::size_t plain_size(const MaskTransitions& t, int width, int height) {
  std::size_t size = 1;
  for_each_plain_run(t, width, height, [&](std::uint64_t n) { size += varint_size(n); });
  return size;
}

class BitWriter {
 public:
  // Appends to out (which it owns until finish()).
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out), size_(out.size()) {
    out_.resize(std::max<std::size_t>({64, 2 * out_.size(), out_.capacity()}));
  }
  // Makes room for `bytes` more bytes; put() itself never checks.
  void reserve(std::size_t bytes) {
    if (size_ + bytes + 8 > out_.size()) out_.resize(std::max(2 * out_.size(), size_ + bytes + 8));
  }
  // Appends the low n bits of v, most significant first; n <= 32. Bytes go out
  // four at a time, so the per-code branch is rarely taken.
  void put(std::uint32_t v, int n) {
    acc_ = (acc_ << n) | v;
    pending_ += n;
    if (pending_ >= 32) {
      pending_ -= 32;
      const std::uint32_t word = big_endian(static_cast<std::uint32_t>(acc_ >> pending_));
      std::memcpy(out_.data() + size_, &word, sizeof word);
      size_ += 4;
    }
  }
  void put_golomb(std::uint64_t n) {
    const std::uint64_t v = n + 1;
    const int k = std::bit_width(v) - 1;
    if (k < 16) {
      put(static_cast<std::uint32_t>(v), 2 * k + 1);  // k zeros then v
    } else {
      put(0, k);
      put(static_cast<std::uint32_t>(v), k + 1);
    }
  }
  // Pads with 0 bits to a whole byte, writes what is pending, trims `out`.
  void finish() {
    const int pad = (8 - pending_ % 8) % 8;
    acc_ <<= pad;
    pending_ += pad;
    out_.resize(size_);
    while (pending_ > 0) {
      pending_ -= 8;
      out_.push_back(static_cast<std::uint8_t>(acc_ >> pending_));
    }
  }

 private:
  static std::uint32_t big_endian(std::uint32_t v) {
    if constexpr (std::endian::native == std::endian::little) return __builtin_bswap32(v);
    return v;
  }
  std::vector<std::uint8_t>& out_;
  std::size_t size_;  // bytes of out_ written
  std::uint64_t acc_ = 0;
  int pending_ = 0;
};

// Code words of mode 1: value, bit count.
struct Code {
  std::uint32_t bits;
  int length;
};
constexpr Code kPass{0b0001, 4};
constexpr Code kHorizontal{0b001, 3};
// Vertical codes indexed by a1 - b1 + 3.
constexpr Code kVertical[7] = {{0b0000010, 7}, {0b000010, 6}, {0b010, 3},    {0b1, 1},
                               {0b011, 3},     {0b000011, 6}, {0b0000011, 7}};

// The b1 / b2 of the format: the first reference transition after a0 that
// changes colour c, and the one after it. `ref` ends with kSentinels copies of
// W; `ir` is kept at the first element > a0 and only moves forward.
struct RefPair {
  std::int64_t b1;
  std::int64_t b2;
};
RefPair find_b1_b2(const Pos* ref, std::size_t& ir, std::int64_t a0, int colour,
                   std::int64_t width) {
  while (ref[ir] <= a0 && ref[ir] < width) ++ir;
  std::size_t ib = ir;
  if (static_cast<int>(ib & 1U) != colour) ++ib;
  const std::int64_t b1 = ref[ib];
  const std::int64_t b2 = b1 < width ? ref[ib + 1] : width;
  return {b1, b2};
}

// One row of mode 1 (see the header): ref and cur are the reference and
// current row's transitions, each followed by the 3 sentinels W, which make
// every lookup below valid without bounds tests.
//
// On a silhouette most transitions lie within 3 columns of a reference
// transition, in runs that cross nothing: there the general coder emits
// V(cur[k] - ref[k + o]) for each k, o being an even offset fixed for the
// run. With a0 = cur[k - 1], the general coder's b1 is ref[k + o] exactly when
// ref[k + o - 2] <= cur[k - 1] < ref[k + o] (o even keeps the colour), and its
// step is that vertical code when also ref[k + o + 1] > cur[k] (no pass) and
// |cur[k] - ref[k + o]| <= 3; ref[k + o - 1] <= cur[k] then carries the first
// condition to k + 1. Such runs are coded directly, without the general
// coder's serial search, which takes the rest (passes, horizontal codes, and
// vertical codes that break a run) and hands back after a vertical step from
// which a run can go on.
void encode_row(BitWriter& bw, const Pos* ref, std::size_t ref_count, const Pos* cur,
                std::size_t count, std::int64_t width) {
  const auto rc = static_cast<std::ptrdiff_t>(ref_count);
  const auto n = static_cast<std::ptrdiff_t>(count);
  std::ptrdiff_t k = 0;  // the next transition of cur to code ...
  std::ptrdiff_t o = 0;  // ... in a run against ref[k + o]
  while (true) {
    for (; k < n && k + o < rc; ++k) {
      const std::int64_t d = std::int64_t{cur[k]} - ref[k + o];
      const bool vertical = d >= -kMaxVertical && d <= kMaxVertical && ref[k + o + 1] > cur[k] &&
                            (k + o == 0 || ref[k + o - 1] <= cur[k]);
      if (!vertical) break;
      const Code& code = kVertical[d + kMaxVertical];
      bw.put(code.bits, code.length);
    }
    if (k == n && k + o == rc) {
      bw.put(kVertical[kMaxVertical].bits, kVertical[kMaxVertical].length);  // V0 to W
      return;
    }
    // The general coder, from a0 = cur[k - 1] (-1 at the row start). ia
    // indexes a1 in cur and its parity is the colour c; ir starts at most at
    // the first reference index > a0 (ref[k + o - 2] <= a0 above).
    std::int64_t a0 = k == 0 ? -1 : cur[k - 1];
    auto ia = static_cast<std::size_t>(k);
    auto ir = static_cast<std::size_t>(std::max<std::ptrdiff_t>(k + o - 1, 0));
    bool resume = false;
    while (a0 < width) {
      // ir usually moves 0, 1 or 2 places: both loads issue at once (ref is
      // sorted), then a rarely taken loop for longer moves.
      ir += static_cast<std::size_t>(ref[ir] <= a0) + static_cast<std::size_t>(ref[ir + 1] <= a0);
      while (ref[ir] <= a0) ++ir;
      const std::size_t ib = ir + ((ir ^ ia) & 1U);
      const std::int64_t b1 = ref[ib];
      const std::int64_t b2 = ref[ib + 1];
      const std::int64_t a1 = cur[ia];
      if (b2 < a1) {
        bw.put(kPass.bits, kPass.length);
        a0 = b2;
        continue;
      }
      const std::int64_t d = a1 - b1;
      if (d >= -kMaxVertical && d <= kMaxVertical) {
        bw.put(kVertical[d + kMaxVertical].bits, kVertical[d + kMaxVertical].length);
        a0 = a1;
        ++ia;
        // A run can go on from k = ia against ref[ib + 1 ...] when
        // ref[ib - 1] <= a1 < ref[ib + 1].
        if (a1 < width && b2 > a1 && (ib == 0 || ref[ib - 1] <= a1)) {
          k = static_cast<std::ptrdiff_t>(ia);
          o = static_cast<std::ptrdiff_t>(ib + 1) - k;
          resume = true;
          break;
        }
        continue;
      }
      bw.put(kHorizontal.bits, kHorizontal.length);
      const std::int64_t start = a0 < 0 ? 0 : a0 + 1;
      bw.put_golomb(static_cast<std::uint64_t>(a1 - start));
      if (a1 < width) {
        const std::int64_t a2 = cur[ia + 1];
        bw.put_golomb(static_cast<std::uint64_t>(a2 - a1 - 1));
        a0 = a2;
        ia += 2;
      } else {
        a0 = width;
      }
    }
    if (!resume) return;
  }
}

std::vector<std::uint8_t> encode_row_relative(const MaskTransitions& t, int width, int height) {
  std::vector<std::uint8_t> out;
  out.reserve(16 + t.used);
  out.push_back(kModeRowRelative);
  if (width == 0 || height == 0) return out;
  BitWriter bw(out);
  const Pos* ref = t.blank.data();
  std::size_t ref_count = 0;
  for (int y = 0; y < height; ++y) {
    const Pos* cur = t.row(y);
    const std::size_t count = t.row_count(y);
    // A code takes at most 3 + 2 * 63 bits and, but for a row's last code and
    // passes (4 bits, two reference transitions), consumes a transition.
    bw.reserve(17 * (count + ref_count + 1));
    encode_row(bw, ref, ref_count, cur, count, width);
    ref = cur;
    ref_count = count;
  }
  bw.finish();
  return out;
}

// ---------------------------------------------------------------------------
// Decoders: a row source yields each row's transitions (validated), a sink
// writes them out.

class PlainSource {
 public:
  PlainSource(std::span<const std::uint8_t> bytes, int width, int height)
      : bytes_(bytes),
        width_(width),
        unassigned_(static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height)) {}

  Status start() {
    // L0, the only run that may be 0; colour_ starts "foreground" so that
    // reading L0 flips it to background.
    colour_ = true;
    if (Status s = read_run(true); !s) return s;
    return Status::ok_status();
  }

  Status next_row() {
    row_.clear();
    if (Status s = refill(); !s) return s;
    if (colour_) row_.push_back(0);
    std::uint64_t x = 0;
    const auto w = static_cast<std::uint64_t>(width_);
    while (true) {
      const std::uint64_t take = std::min(remaining_, w - x);
      x += take;
      remaining_ -= take;
      if (x == w) break;
      if (Status s = refill(); !s) return s;
      row_.push_back(static_cast<Pos>(x));
    }
    return Status::ok_status();
  }

  Status finish() const {
    if (pos_ != bytes_.size()) {
      return error_at(pos_, "mode 0: " + std::to_string(bytes_.size() - pos_) +
                                " trailing byte(s) after the run that completes the mask");
    }
    return Status::ok_status();
  }

  const std::vector<Pos>& row() const { return row_; }

 private:
  Status refill() {
    while (remaining_ == 0) {
      if (Status s = read_run(false); !s) return s;
    }
    return Status::ok_status();
  }

  Status read_run(bool first) {
    const std::size_t at = pos_;
    std::uint64_t v = 0;
    int shift = 0;
    while (true) {
      if (pos_ >= bytes_.size()) {
        if (pos_ == at) {
          return error_at(at, "mode 0: truncated input: it ends with " +
                                  std::to_string(unassigned_) + " pixel(s) not covered by runs");
        }
        return error_at(at, "mode 0: truncated varint");
      }
      const std::uint8_t byte = bytes_[pos_++];
      const std::uint64_t group = byte & 0x7fU;
      if (shift == 63 && group > 1) return error_at(at, "mode 0: overlong varint (over 64 bits)");
      v |= group << shift;
      if ((byte & 0x80U) == 0) {
        if (byte == 0 && pos_ - at > 1) {
          return error_at(at, "mode 0: overlong varint (non-minimal encoding)");
        }
        break;
      }
      shift += 7;
      if (shift > 63) return error_at(at, "mode 0: overlong varint (over 10 bytes)");
    }
    if (v == 0 && !first) return error_at(at, "mode 0: zero-length run (only the first may be 0)");
    if (v > unassigned_) {
      return error_at(at, "mode 0: run of " + std::to_string(v) +
                              " pixel(s) overflows the image (" + std::to_string(unassigned_) +
                              " pixel(s) left)");
    }
    unassigned_ -= v;
    remaining_ = v;
    colour_ = !colour_;
    return Status::ok_status();
  }

  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 1;  // after the mode byte
  int width_;
  std::uint64_t unassigned_;  // pixels not yet covered by a run read
  std::uint64_t remaining_ = 0;  // pixels of the current run not yet placed
  bool colour_ = false;
  std::vector<Pos> row_;
};

class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  // Byte offset (in the whole input) of the next bit.
  std::size_t offset() const { return static_cast<std::size_t>(bit_ / 8); }
  bool at_end() const { return bit_ >= bytes_.size() * 8; }
  // Reads one bit; false when the input is exhausted.
  bool read(int& bit) {
    if (at_end()) return false;
    bit = (bytes_[static_cast<std::size_t>(bit_ / 8)] >> (7 - bit_ % 8)) & 1;
    ++bit_;
    return true;
  }
  std::uint64_t bit_position() const { return bit_; }
  void set_bit_position(std::uint64_t b) { bit_ = b; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::uint64_t bit_ = 8;  // after the mode byte
};

class RowRelativeSource {
 public:
  RowRelativeSource(std::span<const std::uint8_t> bytes, int width)
      : reader_(bytes), bytes_(bytes), width_(width), ref_(kSentinels, width) {}

  Status start() { return Status::ok_status(); }

  Status next_row() {
    cur_.clear();
    const std::int64_t w = width_;
    std::int64_t a0 = -1;
    int colour = 0;
    std::size_t ir = 0;
    while (a0 < w) {
      const std::size_t at = reader_.offset();
      int kind = 0;  // 0 vertical, 1 pass, 2 horizontal
      int delta = 0;
      if (Status s = read_code(kind, delta, at); !s) return s;
      const RefPair b = find_b1_b2(ref_.data(), ir, a0, colour, w);
      if (kind == 1) {
        if (b.b2 >= w) {
          return error_at(at, "mode 1: pass code with no reference transition left in row " +
                                  std::to_string(row_));
        }
        a0 = b.b2;
      } else if (kind == 0) {
        const std::int64_t a1 = b.b1 + delta;
        if (a1 <= a0 || a1 > w) {
          return error_at(at, "mode 1: vertical code puts a transition at column " +
                                  std::to_string(a1) + ", outside (" + std::to_string(a0) + ", " +
                                  std::to_string(w) + "] in row " + std::to_string(row_));
        }
        if (a1 < w) cur_.push_back(static_cast<Pos>(a1));
        a0 = a1;
        colour ^= 1;
      } else {
        std::uint64_t n1 = 0;
        if (Status s = read_golomb(n1); !s) return s;
        const std::int64_t start = a0 < 0 ? 0 : a0 + 1;
        if (n1 > static_cast<std::uint64_t>(w - start)) {
          return error_at(at, "mode 1: horizontal run of " + std::to_string(n1 + (a0 < 0 ? 0 : 1)) +
                                  " pixel(s) from column " + std::to_string(std::max<std::int64_t>(a0, 0)) +
                                  " overflows row " + std::to_string(row_) + " (width " +
                                  std::to_string(w) + ")");
        }
        const std::int64_t a1 = start + static_cast<std::int64_t>(n1);
        if (a1 == w) {
          a0 = w;
          continue;
        }
        std::uint64_t n2 = 0;
        if (Status s = read_golomb(n2); !s) return s;
        if (n2 >= static_cast<std::uint64_t>(w - a1)) {
          return error_at(at, "mode 1: horizontal run of " + std::to_string(n2 + 1) +
                                  " pixel(s) from column " + std::to_string(a1) + " overflows row " +
                                  std::to_string(row_) + " (width " + std::to_string(w) + ")");
        }
        const std::int64_t a2 = a1 + 1 + static_cast<std::int64_t>(n2);
        cur_.push_back(static_cast<Pos>(a1));
        if (a2 < w) cur_.push_back(static_cast<Pos>(a2));
        a0 = a2;
      }
    }
    // The row becomes the next row's reference.
    ref_.assign(cur_.begin(), cur_.end());
    ref_.insert(ref_.end(), kSentinels, width_);
    ++row_;
    return Status::ok_status();
  }

  Status finish() {
    const std::uint64_t bit = reader_.bit_position();
    if (bit % 8 != 0) {
      const std::size_t byte = static_cast<std::size_t>(bit / 8);
      const auto mask = static_cast<std::uint8_t>(0xffU >> (bit % 8));
      if ((bytes_[byte] & mask) != 0) {
        return error_at(byte, "mode 1: nonzero padding bits after the last row");
      }
      reader_.set_bit_position((bit / 8 + 1) * 8);
    }
    const std::size_t end = static_cast<std::size_t>(reader_.bit_position() / 8);
    if (end != bytes_.size()) {
      return error_at(end, "mode 1: " + std::to_string(bytes_.size() - end) +
                               " trailing byte(s) after the last row");
    }
    return Status::ok_status();
  }

  const std::vector<Pos>& row() const { return cur_; }

 private:
  Status truncated(std::size_t at) const {
    return error_at(at, "mode 1: truncated input in row " + std::to_string(row_));
  }

  Status read_code(int& kind, int& delta, std::size_t at) {
    int zeros = 0;
    int bit = 0;
    while (true) {
      if (!reader_.read(bit)) return truncated(at);
      if (bit == 1) break;
      if (++zeros == 6) {
        return error_at(at, "mode 1: invalid code (six 0 bits) in row " + std::to_string(row_));
      }
    }
    switch (zeros) {
      case 0:
        kind = 0;
        delta = 0;
        return Status::ok_status();
      case 2:
        kind = 2;
        return Status::ok_status();
      case 3:
        kind = 1;
        return Status::ok_status();
      default:
        break;
    }
    // 01x, 00001x, 000001x: x = 1 right, 0 left.
    if (!reader_.read(bit)) return truncated(at);
    const int magnitude = zeros == 1 ? 1 : zeros - 2;
    kind = 0;
    delta = bit == 1 ? magnitude : -magnitude;
    return Status::ok_status();
  }

  Status read_golomb(std::uint64_t& n) {
    const std::size_t at = reader_.offset();
    int zeros = 0;
    int bit = 0;
    while (true) {
      if (!reader_.read(bit)) return truncated(at);
      if (bit == 1) break;
      if (++zeros > kMaxGolombZeros) {
        return error_at(at, "mode 1: overlong run length (over 31 leading 0 bits) in row " +
                                std::to_string(row_));
      }
    }
    std::uint64_t v = 1;
    for (int i = 0; i < zeros; ++i) {
      if (!reader_.read(bit)) return truncated(at);
      v = (v << 1) | static_cast<std::uint64_t>(bit);
    }
    n = v - 1;
    return Status::ok_status();
  }

  BitReader reader_;
  std::span<const std::uint8_t> bytes_;
  int width_;
  int row_ = 0;
  std::vector<Pos> ref_;
  std::vector<Pos> cur_;
};

// Writes one row from transitions (non-decreasing, each <= w).
void fill_row(std::uint8_t* row, std::int64_t w, const std::vector<Pos>& t, std::uint8_t fg) {
  std::int64_t x = 0;
  std::uint8_t v = 0;
  for (const Pos p : t) {
    std::memset(row + x, v, static_cast<std::size_t>(p - x));
    x = p;
    v = v != 0 ? 0 : fg;
  }
  std::memset(row + x, v, static_cast<std::size_t>(w - x));
}

class FullSink {
 public:
  FullSink(std::uint8_t* out, int width, std::ptrdiff_t stride, std::uint8_t fg)
      : out_(out), width_(width), stride_(stride), fg_(fg) {}
  void row(int y, const std::vector<Pos>& t) {
    fill_row(out_ + static_cast<std::ptrdiff_t>(y) * stride_, width_, t, fg_);
  }

 private:
  std::uint8_t* out_;
  int width_;
  std::ptrdiff_t stride_;
  std::uint8_t fg_;
};

// Nearest-neighbour: dst (x, y) <- src (floor(x*sw/dw), floor(y*sh/dh)).
// dst rows j with floor(j*sh/dh) == y are j in [ceil(y*dh/sh), ceil((y+1)*dh/sh));
// src transition t maps to dst column ceil(t*dw/sw) (the first x sampling >= t).
class ResizeSink {
 public:
  ResizeSink(std::uint8_t* out, int src_w, int src_h, int dst_w, int dst_h, std::ptrdiff_t stride,
             std::uint8_t fg)
      : out_(out), sw_(src_w), sh_(src_h), dw_(dst_w), dh_(dst_h), stride_(stride), fg_(fg) {}
  void row(int y, const std::vector<Pos>& t) {
    const std::int64_t j_begin = ceil_div(static_cast<std::int64_t>(y) * dh_, sh_);
    const std::int64_t j_end = ceil_div((static_cast<std::int64_t>(y) + 1) * dh_, sh_);
    if (j_begin >= j_end || dw_ == 0) return;
    mapped_.clear();
    for (const Pos p : t) mapped_.push_back(static_cast<Pos>(ceil_div(p * dw_, sw_)));
    std::uint8_t* first = out_ + j_begin * stride_;
    fill_row(first, dw_, mapped_, fg_);
    for (std::int64_t j = j_begin + 1; j < j_end; ++j) {
      std::memcpy(out_ + j * stride_, first, static_cast<std::size_t>(dw_));
    }
  }

 private:
  static std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return (a + b - 1) / b; }
  std::uint8_t* out_;
  std::int64_t sw_, sh_, dw_, dh_;
  std::ptrdiff_t stride_;
  std::uint8_t fg_;
  std::vector<Pos> mapped_;
};

template <typename Source, typename Sink>
Status run_decoder(Source& source, int height, bool has_rows, Sink& sink) {
  if (Status s = source.start(); !s) return s;
  if (has_rows) {
    for (int y = 0; y < height; ++y) {
      if (Status s = source.next_row(); !s) return s;
      sink.row(y, source.row());
    }
  }
  return source.finish();
}

template <typename Sink>
Status decode_with(std::span<const std::uint8_t> bytes, int width, int height, Sink& sink) {
  if (bytes.empty()) return error_at(0, "empty input (no mode byte)");
  const bool has_rows = width > 0 && height > 0;
  switch (bytes[0]) {
    case kModePlain: {
      PlainSource source(bytes, width, height);
      return run_decoder(source, height, has_rows, sink);
    }
    case kModeRowRelative: {
      RowRelativeSource source(bytes, width);
      return run_decoder(source, height, has_rows, sink);
    }
    default: {
      static constexpr char kHex[] = "0123456789abcdef";
      const std::string hex{'0', 'x', kHex[bytes[0] >> 4], kHex[bytes[0] & 15]};
      return error_at(0, "unknown mode byte " + hex + " (this decoder knows 0x00 and 0x01)");
    }
  }
}

Status check_size(int width, int height, const char* what) {
  if (width < 0 || height < 0) {
    return Status::error(std::string("rle: negative ") + what + " size " + std::to_string(width) +
                         "x" + std::to_string(height));
  }
  return Status::ok_status();
}

Status check_output(const std::uint8_t* out, int width, int height, std::ptrdiff_t stride) {
  if (stride < width) {
    return Status::error("rle: output stride " + std::to_string(stride) + " is less than width " +
                         std::to_string(width));
  }
  if (out == nullptr && width > 0 && height > 0) return Status::error("rle: null output buffer");
  return Status::ok_status();
}

}  // namespace

std::vector<std::uint8_t> encode_mask(const std::uint8_t* pixels, int width, int height,
                                      std::ptrdiff_t stride, Mode mode) {
  if (width < 0 || height < 0) throw std::invalid_argument("rle::encode_mask: negative size");
  if (stride < width) throw std::invalid_argument("rle::encode_mask: stride less than width");
  if (pixels == nullptr && width > 0 && height > 0) {
    throw std::invalid_argument("rle::encode_mask: null pixels");
  }
  thread_local MaskTransitions t;
  transitions_of(pixels, width, height, stride, t);
  switch (mode) {
    case Mode::plain_runs:
      return encode_plain(t, width, height);
    case Mode::row_relative:
      return encode_row_relative(t, width, height);
    case Mode::automatic:
      break;
    default:
      throw std::invalid_argument("rle::encode_mask: unknown mode");
  }
  std::vector<std::uint8_t> relative = encode_row_relative(t, width, height);
  // Mode 0 has a run per transition not at column 0, each at least one byte:
  // when that bound already loses, skip computing its exact size.
  std::size_t plain_lower_bound = 2;
  for (int y = 0; y < height; ++y) {
    const std::size_t n = t.row_count(y);
    plain_lower_bound += n - (n > 0 && t.row(y)[0] == 0 ? 1 : 0);
  }
  if (plain_lower_bound < relative.size() && plain_size(t, width, height) < relative.size()) {
    return encode_plain(t, width, height);
  }
  return relative;
}

Status decode_mask(std::span<const std::uint8_t> bytes, int width, int height, std::uint8_t* out,
                   std::ptrdiff_t out_stride, std::uint8_t foreground) {
  if (Status s = check_size(width, height, "mask"); !s) return s;
  if (Status s = check_output(out, width, height, out_stride); !s) return s;
  FullSink sink(out, width, out_stride, foreground);
  return decode_with(bytes, width, height, sink);
}

Status decode_mask_resized(std::span<const std::uint8_t> bytes, int src_width, int src_height,
                           int dst_width, int dst_height, std::uint8_t* out,
                           std::ptrdiff_t out_stride, std::uint8_t foreground) {
  if (Status s = check_size(src_width, src_height, "source"); !s) return s;
  if (Status s = check_size(dst_width, dst_height, "destination"); !s) return s;
  if ((dst_width > 0 && src_width == 0) || (dst_height > 0 && src_height == 0)) {
    return Status::error("rle: cannot resize a " + std::to_string(src_width) + "x" +
                         std::to_string(src_height) + " mask to " + std::to_string(dst_width) +
                         "x" + std::to_string(dst_height));
  }
  if (Status s = check_output(out, dst_width, dst_height, out_stride); !s) return s;
  ResizeSink sink(out, src_width, src_height, dst_width, dst_height, out_stride, foreground);
  return decode_with(bytes, src_width, src_height, sink);
}

Result<Mode> encoded_mode(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return error_at(0, "empty input (no mode byte)");
  if (bytes[0] == kModePlain) return Mode::plain_runs;
  if (bytes[0] == kModeRowRelative) return Mode::row_relative;
  return error_at(0, "unknown mode byte");
}

}  // namespace pomnet::rle
