// pomnet::rle: round trips, exact bytes of the documented format, rejection of
// corrupt input, and the resized decode against a straightforward resampler.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "pomnet/rle.hpp"

namespace pomnet::rle {
namespace {

using Bytes = std::vector<std::uint8_t>;

// A width x height mask, row-major, no padding.
struct Mask {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
  std::uint8_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  std::uint8_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

Mask make_mask(int w, int h, std::uint8_t value = 0) {
  return Mask{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h, value)};
}

// Independent pixels, foreground with probability p, values in 1..255.
Mask random_mask(std::mt19937& rng, int w, int h, double p) {
  Mask m = make_mask(w, h);
  std::bernoulli_distribution fg(p);
  std::uniform_int_distribution<int> value(1, 255);
  for (auto& px : m.pixels) px = fg(rng) ? static_cast<std::uint8_t>(value(rng)) : 0;
  return m;
}

// Overlapping rectangles (shapes whose edges line up across rows, the case
// mode 1 is made for) plus a little noise.
Mask blob_mask(std::mt19937& rng, int w, int h) {
  Mask m = make_mask(w, h);
  std::uniform_int_distribution<int> count(0, 6);
  std::uniform_int_distribution<int> xs(0, w - 1);
  std::uniform_int_distribution<int> ys(0, h - 1);
  std::bernoulli_distribution noise(0.01);
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    int x0 = xs(rng), x1 = xs(rng), y0 = ys(rng), y1 = ys(rng);
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) m.at(x, y) = 255;
    }
  }
  for (auto& px : m.pixels) {
    if (noise(rng)) px = px != 0 ? 0 : 1;
  }
  return m;
}

Mask checkerboard(int w, int h) {
  Mask m = make_mask(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) m.at(x, y) = ((x + y) % 2 != 0) ? 255 : 0;
  }
  return m;
}

Bytes encode(const Mask& m, Mode mode) {
  return encode_mask(m.pixels.empty() ? nullptr : m.pixels.data(), m.width, m.height, m.width,
                     mode);
}

// Decodes into a buffer with a padded stride and guard bytes everywhere
// outside the mask, and checks the guards survive.
Mask decode_checked(const Bytes& bytes, int w, int h, std::uint8_t fg = 1) {
  const int stride = w + 3;
  constexpr std::uint8_t kGuard = 0xa5;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(stride) * h + 16, kGuard);
  const Status s = decode_mask(bytes, w, h, buf.data() + 8, stride, fg);
  EXPECT_TRUE(s.ok()) << s.message;
  Mask m = make_mask(w, h);
  for (std::size_t i = 0; i < buf.size(); ++i) {
    const std::ptrdiff_t rel = static_cast<std::ptrdiff_t>(i) - 8;
    const bool inside = rel >= 0 && rel < static_cast<std::ptrdiff_t>(stride) * h &&
                        rel % stride < w;
    if (inside) {
      m.at(static_cast<int>(rel % stride), static_cast<int>(rel / stride)) = buf[i];
    } else {
      EXPECT_EQ(buf[i], kGuard) << "decoder wrote outside the mask at buffer index " << i;
    }
  }
  return m;
}

// Expected decode: 0 or fg.
Mask binarised(const Mask& m, std::uint8_t fg = 1) {
  Mask b = m;
  for (auto& px : b.pixels) px = px != 0 ? fg : 0;
  return b;
}

void expect_round_trip(const Mask& m, const std::string& what) {
  for (Mode mode : {Mode::plain_runs, Mode::row_relative, Mode::automatic}) {
    SCOPED_TRACE(what + " mode " + std::to_string(static_cast<int>(mode)));
    const Bytes bytes = encode(m, mode);
    ASSERT_FALSE(bytes.empty());
    if (mode != Mode::automatic) {
      EXPECT_EQ(bytes[0], static_cast<std::uint8_t>(mode));
    }
    const Mask back = decode_checked(bytes, m.width, m.height, 1);
    EXPECT_EQ(back.pixels, binarised(m).pixels);
    const Mask back255 = decode_checked(bytes, m.width, m.height, 255);
    EXPECT_EQ(back255.pixels, binarised(m, 255).pixels);
  }
  // automatic keeps the smaller encoding
  const std::size_t plain = encode(m, Mode::plain_runs).size();
  const std::size_t relative = encode(m, Mode::row_relative).size();
  EXPECT_EQ(encode(m, Mode::automatic).size(), std::min(plain, relative)) << what;
}

TEST(RleRoundTrip, SpecialMasks) {
  expect_round_trip(make_mask(1, 1, 0), "1x1 background");
  expect_round_trip(make_mask(1, 1, 255), "1x1 foreground");
  expect_round_trip(make_mask(0, 0), "0x0");
  expect_round_trip(make_mask(0, 5), "0x5");
  expect_round_trip(make_mask(5, 0), "5x0");
  expect_round_trip(make_mask(640, 480, 0), "all background 640x480");
  expect_round_trip(make_mask(640, 480, 255), "all foreground 640x480");
  expect_round_trip(make_mask(1, 300, 255), "foreground column");
  expect_round_trip(checkerboard(1, 300), "alternating column");
  expect_round_trip(checkerboard(300, 1), "alternating row");
  expect_round_trip(checkerboard(160, 120), "checkerboard 160x120");
  expect_round_trip(checkerboard(17, 9), "checkerboard 17x9");
  Mask column = make_mask(50, 40);
  for (int y = 0; y < 40; ++y) column.at(23, y) = 255;
  expect_round_trip(column, "single-pixel column");
  Mask edges = make_mask(31, 7);
  for (int y = 0; y < 7; ++y) edges.at(0, y) = edges.at(30, y) = 1;
  expect_round_trip(edges, "first and last columns");
  Mask diagonal = make_mask(40, 40);
  for (int i = 0; i < 40; ++i) diagonal.at(i, i) = diagonal.at(39 - i, i) = 9;
  expect_round_trip(diagonal, "diagonals");
}

TEST(RleRoundTrip, RandomMasksOfManySizes) {
  std::mt19937 rng(1234);
  const int sizes[][2] = {{1, 1},  {1, 2},   {2, 1},   {1, 37},  {37, 1},  {2, 2},   {3, 5},
                          {7, 7},  {8, 8},   {9, 3},   {15, 16}, {16, 15}, {17, 33}, {63, 2},
                          {64, 64}, {65, 1}, {100, 75}, {160, 120}, {321, 7}, {640, 480}};
  for (const auto& size : sizes) {
    for (double p : {0.0, 0.02, 0.3, 0.5, 0.9, 1.0}) {
      const Mask m = random_mask(rng, size[0], size[1], p);
      expect_round_trip(m, std::to_string(size[0]) + "x" + std::to_string(size[1]) + " p=" +
                               std::to_string(p));
    }
    for (int i = 0; i < 4; ++i) {
      expect_round_trip(blob_mask(rng, size[0], size[1]),
                        "blobs " + std::to_string(size[0]) + "x" + std::to_string(size[1]));
    }
  }
}

TEST(RleRoundTrip, EncoderHonoursStride) {
  std::mt19937 rng(7);
  const Mask m = blob_mask(rng, 45, 30);
  const int stride = 64;
  std::vector<std::uint8_t> padded(static_cast<std::size_t>(stride) * 30, 0xff);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 45; ++x) padded[static_cast<std::size_t>(y) * stride + x] = m.at(x, y);
  }
  for (Mode mode : {Mode::plain_runs, Mode::row_relative}) {
    EXPECT_EQ(encode_mask(padded.data(), 45, 30, stride, mode), encode(m, mode));
  }
}

// ---------------------------------------------------------------------------
// The exact bytes of the header's format description.

// 4x2:  row 0 = . # # .   row 1 = . # # #
Mask small_example() {
  Mask m = make_mask(4, 2);
  m.at(1, 0) = m.at(2, 0) = 1;
  m.at(1, 1) = m.at(2, 1) = m.at(3, 1) = 1;
  return m;
}

TEST(RleFormat, PlainRunsBytes) {
  // runs across rows: bg 1, fg 2, bg 2 (end of row 0 + start of row 1), fg 3
  EXPECT_EQ(encode(small_example(), Mode::plain_runs), (Bytes{0x00, 1, 2, 2, 3}));
  EXPECT_EQ(encode(make_mask(4, 2, 1), Mode::plain_runs), (Bytes{0x00, 0, 8}));
  EXPECT_EQ(encode(make_mask(100, 2), Mode::plain_runs), (Bytes{0x00, 0xc8, 0x01}));
  EXPECT_EQ(encode(make_mask(0, 0), Mode::plain_runs), (Bytes{0x00, 0x00}));
}

TEST(RleFormat, RowRelativeBytes) {
  // row 0 (reference all background, b1 = W = 4): a1 = 1 -> VL3 0000010;
  // a1 = 3 -> VL1 010; a1 = W -> V0 1.  row 1 (reference 1, 3): a1 = 1 = b1 ->
  // V0 1; a1 = W, b1 = 3 -> VR1 011.  0000010 010 1 1 011 + 00 padding = 04 b6.
  EXPECT_EQ(encode(small_example(), Mode::row_relative), (Bytes{0x01, 0x04, 0xb6}));
  EXPECT_EQ(encode(small_example(), Mode::automatic), (Bytes{0x01, 0x04, 0xb6}));
  // all background: one V0 per row
  EXPECT_EQ(encode(make_mask(10, 3), Mode::row_relative), (Bytes{0x01, 0xe0}));
  EXPECT_EQ(encode(make_mask(0, 3), Mode::row_relative), (Bytes{0x01}));
  // 10x1 with one foreground pixel at 5: H, n1 = 5 (00110), n2 = 0 (1), then
  // a0 = 6, a1 = W, b1 = W -> V0.  001 00110 1 1 -> 0010 0110 11(000000)
  Mask dot = make_mask(10, 1);
  dot.at(5, 0) = 1;
  EXPECT_EQ(encode(dot, Mode::row_relative), (Bytes{0x01, 0x26, 0xc0}));
  // 10x2, the same dot in both rows: row 1 = V0 V0 V0 -> 111 after row 0's bits
  Mask dots = make_mask(10, 2);
  dots.at(5, 0) = dots.at(5, 1) = 1;
  EXPECT_EQ(encode(dots, Mode::row_relative), (Bytes{0x01, 0x26, 0xf8}));
  // 10x2, dot in row 0 only: row 1 = P (0001) then V0 -> 001001101 1 0001 1
  Mask one_dot = make_mask(10, 2);
  one_dot.at(5, 0) = 1;
  EXPECT_EQ(encode(one_dot, Mode::row_relative), (Bytes{0x01, 0x26, 0xc6}));
}

TEST(RleFormat, EncodedMode) {
  EXPECT_EQ(*encoded_mode(Bytes{0x00, 1}), Mode::plain_runs);
  EXPECT_EQ(*encoded_mode(Bytes{0x01}), Mode::row_relative);
  EXPECT_FALSE(encoded_mode(Bytes{}).ok());
  EXPECT_FALSE(encoded_mode(Bytes{0x02}).ok());
}

// ---------------------------------------------------------------------------
// Corrupt input

std::string decode_error(const Bytes& bytes, int w, int h) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h + 1);
  const Status s = decode_mask(bytes, w, h, out.data(), w);
  // The resized decoder validates identically.
  std::vector<std::uint8_t> small(static_cast<std::size_t>(w) * h * 4 + 1);
  const Status r = decode_mask_resized(bytes, w, h, 2 * w, 2 * h, small.data(), 2 * w);
  EXPECT_EQ(s.message, r.message);
  return s.message;
}

#define EXPECT_REJECTED(bytes, w, h, text)                                 \
  do {                                                                     \
    const std::string msg_ = decode_error(bytes, w, h);                    \
    EXPECT_NE(msg_.find(text), std::string::npos) << "message: " << msg_; \
  } while (0)

TEST(RleCorrupt, Header) {
  EXPECT_REJECTED(Bytes{}, 4, 2, "empty input (no mode byte) at byte offset 0");
  EXPECT_REJECTED((Bytes{0x02, 0x08}), 4, 2, "unknown mode byte 0x02");
  EXPECT_REJECTED((Bytes{0xff}), 4, 2, "unknown mode byte 0xff");
}

TEST(RleCorrupt, PlainRuns) {
  EXPECT_REJECTED((Bytes{0x00}), 4, 2, "truncated input: it ends with 8 pixel(s) not covered by runs at byte offset 1");
  EXPECT_REJECTED((Bytes{0x00, 1, 2}), 4, 2, "truncated input: it ends with 5 pixel(s) not covered by runs at byte offset 3");
  EXPECT_REJECTED((Bytes{0x00, 0x80}), 4, 2, "truncated varint at byte offset 1");
  EXPECT_REJECTED((Bytes{0x00, 0x88, 0x00}), 4, 2, "overlong varint (non-minimal encoding) at byte offset 1");
  EXPECT_REJECTED((Bytes{0x00, 1, 0x87, 0x80, 0x00}), 4, 2, "overlong varint (non-minimal encoding) at byte offset 2");
  Bytes eleven{0x00};
  for (int i = 0; i < 10; ++i) eleven.push_back(0x80);
  eleven.push_back(0x01);
  EXPECT_REJECTED(eleven, 4, 2, "overlong varint (over 10 bytes) at byte offset 1");
  Bytes too_big{0x00};
  for (int i = 0; i < 9; ++i) too_big.push_back(0xff);
  too_big.push_back(0x02);
  EXPECT_REJECTED(too_big, 4, 2, "overlong varint (over 64 bits) at byte offset 1");
  EXPECT_REJECTED((Bytes{0x00, 9}), 4, 2, "run of 9 pixel(s) overflows the image (8 pixel(s) left) at byte offset 1");
  EXPECT_REJECTED((Bytes{0x00, 3, 6}), 4, 2, "run of 6 pixel(s) overflows the image (5 pixel(s) left) at byte offset 2");
  EXPECT_REJECTED((Bytes{0x00, 1, 0, 7}), 4, 2, "zero-length run (only the first may be 0) at byte offset 2");
  EXPECT_REJECTED((Bytes{0x00, 8, 0}), 4, 2, "1 trailing byte(s) after the run that completes the mask at byte offset 2");
  EXPECT_REJECTED((Bytes{0x00, 0, 8, 1, 2}), 4, 2, "2 trailing byte(s)");
  EXPECT_REJECTED((Bytes{0x00, 1}), 0, 0, "overflows the image (0 pixel(s) left)");
}

TEST(RleCorrupt, RowRelative) {
  const Bytes good{0x01, 0x04, 0xb6};  // small_example()
  ASSERT_EQ(decode_error(good, 4, 2), "");
  EXPECT_REJECTED((Bytes{0x01, 0x04}), 4, 2, "mode 1: truncated input in row 0 at byte offset 1");
  EXPECT_REJECTED((Bytes{0x01, 0x04, 0xa0}), 4, 2, "mode 1: truncated input in row 1 at byte offset 2");
  EXPECT_REJECTED((Bytes{0x01}), 4, 2, "mode 1: truncated input in row 0 at byte offset 1");
  EXPECT_REJECTED((Bytes{0x01, 0x04, 0xb6, 0x00}), 4, 2, "mode 1: 1 trailing byte(s) after the last row at byte offset 3");
  EXPECT_REJECTED((Bytes{0x01, 0x04, 0xb7}), 4, 2, "mode 1: nonzero padding bits after the last row at byte offset 2");
  EXPECT_REJECTED((Bytes{0x01, 0x00}), 4, 2, "mode 1: invalid code (six 0 bits) in row 0 at byte offset 1");
  // P in row 0: the reference (all background) has no transition to pass
  EXPECT_REJECTED((Bytes{0x01, 0x10}), 4, 1, "mode 1: pass code with no reference transition left in row 0 at byte offset 1");
  // VR1 in row 0: a1 = W + 1
  EXPECT_REJECTED((Bytes{0x01, 0x60}), 4, 1, "vertical code puts a transition at column 5, outside (-1, 4] in row 0 at byte offset 1");
  // V0 ends row 0; then VL1 with b1 = W = 4 gives a1 = 3 then VL1 again: b1 = 4, a1 = 3 <= a0
  EXPECT_REJECTED((Bytes{0x01, 0xa4}), 4, 2, "vertical code puts a transition at column 3, outside (3, 4] in row 1");
  // H with n1 = 5 on a 4-wide row: 001 00110
  EXPECT_REJECTED((Bytes{0x01, 0x26}), 4, 1, "horizontal run of 5 pixel(s) from column 0 overflows row 0 (width 4) at byte offset 1");
  // H with n1 = 0, n2 = 4 (run of 5): 001 1 00101
  EXPECT_REJECTED((Bytes{0x01, 0x32, 0x80}), 4, 1, "horizontal run of 5 pixel(s) from column 0 overflows row 0");
  // H then 32 zero bits: overlong exp-Golomb
  EXPECT_REJECTED((Bytes{0x01, 0x20, 0, 0, 0, 0}), 4, 1, "overlong run length (over 31 leading 0 bits) in row 0 at byte offset 1");
  // H then a truncated exp-Golomb
  EXPECT_REJECTED((Bytes{0x01, 0x20}), 4, 1, "mode 1: truncated input in row 0");
}

TEST(RleCorrupt, BadArguments) {
  std::vector<std::uint8_t> out(64);
  EXPECT_NE(decode_mask(Bytes{0x00, 8}, -4, 2, out.data(), 4).message.find("negative"),
            std::string::npos);
  EXPECT_NE(decode_mask(Bytes{0x00, 8}, 4, 2, out.data(), 3).message.find("stride"),
            std::string::npos);
  EXPECT_NE(decode_mask(Bytes{0x00, 8}, 4, 2, nullptr, 4).message.find("null"), std::string::npos);
  EXPECT_NE(decode_mask_resized(Bytes{0x00, 0}, 0, 0, 4, 4, out.data(), 4).message.find("cannot resize"),
            std::string::npos);
  EXPECT_THROW((void)encode_mask(out.data(), -1, 2, 4), std::invalid_argument);
  EXPECT_THROW((void)encode_mask(out.data(), 4, 2, 3), std::invalid_argument);
}

// Decoding with the wrong size: the documented guarantees.
TEST(RleCorrupt, WrongSize) {
  std::mt19937 rng(99);
  int width_caught = 0;
  int width_tries = 0;
  for (int i = 0; i < 40; ++i) {
    const Mask m = blob_mask(rng, 60 + i, 40);
    const Bytes plain = encode(m, Mode::plain_runs);
    const Bytes relative = encode(m, Mode::row_relative);
    // A different pixel count always fails in mode 0.
    EXPECT_NE(decode_error(plain, m.width, m.height + 1), "");
    EXPECT_NE(decode_error(plain, m.width - 1, m.height), "");
    EXPECT_NE(decode_error(plain, m.width + 1, m.height), "");
    // A different height always fails in mode 1.
    EXPECT_NE(decode_error(relative, m.width, m.height + 1), "");
    EXPECT_NE(decode_error(relative, m.width, m.height - 1), "");
    // A narrower width usually fails in mode 1 (not guaranteed).
    width_caught += decode_error(relative, m.width - 7, m.height).empty() ? 0 : 1;
    ++width_tries;
  }
  EXPECT_GT(width_caught, width_tries / 2);
}

// Every truncation of a valid encoding fails, and so does every appended byte.
TEST(RleCorrupt, EveryTruncationAndExtension) {
  std::mt19937 rng(5);
  for (int i = 0; i < 10; ++i) {
    const Mask m = blob_mask(rng, 33, 21);
    for (Mode mode : {Mode::plain_runs, Mode::row_relative}) {
      const Bytes bytes = encode(m, mode);
      for (std::size_t n = 0; n < bytes.size(); ++n) {
        const Bytes cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
        EXPECT_NE(decode_error(cut, 33, 21), "") << "prefix of " << n << " bytes accepted";
      }
      Bytes longer = bytes;
      longer.push_back(0);
      EXPECT_NE(decode_error(longer, 33, 21), "");
    }
  }
}

// Random byte strings never crash and never write outside the output.
TEST(RleCorrupt, RandomBytesStayInBounds) {
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> len(0, 40);
  std::uniform_int_distribution<int> dim(0, 12);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    Bytes bytes(static_cast<std::size_t>(len(rng)));
    for (auto& b : bytes) b = static_cast<std::uint8_t>(byte(rng));
    if (!bytes.empty()) bytes[0] &= 1;
    const int w = dim(rng);
    const int h = dim(rng);
    std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h, 0x77);
    const Status s = decode_mask(bytes, w, h, out.data(), w);
    if (s.ok()) {
      ++accepted;
      for (auto px : out) EXPECT_TRUE(px == 0 || px == 1);
      // what decodes re-encodes to the same mask
      Mask m{w, h, out};
      EXPECT_EQ(decode_checked(encode(m, Mode::automatic), w, h).pixels, out);
    }
  }
  EXPECT_GT(accepted, 0);
}

// ---------------------------------------------------------------------------
// Resized decode

// The documented nearest rule, written the obvious way from the full mask.
Mask naive_resize(const Mask& src, int dw, int dh) {
  Mask dst = make_mask(dw, dh);
  for (int y = 0; y < dh; ++y) {
    const auto sy = static_cast<int>(static_cast<std::int64_t>(y) * src.height / dh);
    for (int x = 0; x < dw; ++x) {
      const auto sx = static_cast<int>(static_cast<std::int64_t>(x) * src.width / dw);
      dst.at(x, y) = src.at(sx, sy);
    }
  }
  return dst;
}

Mask decode_resized_checked(const Bytes& bytes, int sw, int sh, int dw, int dh) {
  const int stride = dw + 5;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(stride) * dh, 0xa5);
  const Status s = decode_mask_resized(bytes, sw, sh, dw, dh, buf.data(), stride, 1);
  EXPECT_TRUE(s.ok()) << s.message;
  Mask m = make_mask(dw, dh);
  for (int y = 0; y < dh; ++y) {
    for (int x = 0; x < stride; ++x) {
      const std::uint8_t v = buf[static_cast<std::size_t>(y) * stride + x];
      if (x < dw) {
        m.at(x, y) = v;
      } else {
        EXPECT_EQ(v, 0xa5) << "wrote into the stride padding";
      }
    }
  }
  return m;
}

TEST(RleResized, MatchesNaiveNearestNeighbour) {
  std::mt19937 rng(31);
  const int sizes[][4] = {{160, 120, 640, 480}, {640, 480, 160, 120}, {640, 480, 100, 75},
                          {160, 120, 160, 120}, {160, 120, 161, 119}, {7, 5, 3, 11},
                          {1, 1, 9, 4},         {9, 4, 1, 1},         {33, 17, 100, 3},
                          {100, 3, 33, 17},     {64, 48, 0, 0},       {64, 48, 10, 0},
                          {37, 23, 123, 77},    {123, 77, 37, 23}};
  for (const auto& s : sizes) {
    for (int i = 0; i < 4; ++i) {
      const Mask m = i % 2 == 0 ? blob_mask(rng, s[0], s[1]) : random_mask(rng, s[0], s[1], 0.3);
      const Mask expected = naive_resize(binarised(m), s[2], s[3]);
      for (Mode mode : {Mode::plain_runs, Mode::row_relative}) {
        SCOPED_TRACE(std::to_string(s[0]) + "x" + std::to_string(s[1]) + " -> " +
                     std::to_string(s[2]) + "x" + std::to_string(s[3]));
        const Mask got = decode_resized_checked(encode(m, mode), s[0], s[1], s[2], s[3]);
        EXPECT_EQ(got.pixels, expected.pixels);
      }
    }
  }
}

TEST(RleResized, RandomSizes) {
  std::mt19937 rng(77);
  std::uniform_int_distribution<int> dim(1, 90);
  for (int i = 0; i < 300; ++i) {
    const int sw = dim(rng), sh = dim(rng), dw = dim(rng), dh = dim(rng);
    const Mask m = blob_mask(rng, sw, sh);
    const Mask got = decode_resized_checked(encode(m, Mode::automatic), sw, sh, dw, dh);
    EXPECT_EQ(got.pixels, naive_resize(binarised(m), dw, dh).pixels)
        << sw << "x" << sh << " -> " << dw << "x" << dh;
  }
}

}  // namespace
}  // namespace pomnet::rle
