#pragma once
// pomnet RLE: the byte format of a binary silhouette mask (the `mask` field of
// the Silhouette topic) and its encoder and validating decoder.
//
// Pure code: standard library plus pomnet::core only, no OpenCV (see
// pomnet/rle_cv.hpp for the cv::Mat adapter), no exceptions on the decode path.
//
// ============================================================================
// Byte format, version 1
// ============================================================================
// The mask's width W and height H are NOT in the bytes: they travel beside them
// (Silhouette.width / Silhouette.height) and the decoder is told them. Pixels are
// binary: background (0) or foreground (1). The encoder reads any nonzero input
// byte as foreground. Pixel (x, y) is column x in [0, W), row y in [0, H), rows
// top to bottom, row-major.
//
// Byte 0 is the mode byte:
//   0x00  mode 0, plain runs
//   0x01  mode 1, row-relative transitions (two-dimensional, fax-Group-4-like)
//   other values are reserved; a decoder rejects them.
// Bytes 1.. are the body of that mode. Nothing may follow the body.
//
// A "transition" of a row is a column x where the pixel colour differs from
// the pixel on its left, the pixel left of column 0 counting as background.
// A row's transitions t0 < t1 < ... alternate background->foreground (even
// index) and foreground->background (odd index). Column W is not a transition.
//
// ---- Mode 0: plain runs ----------------------------------------------------
// The W*H pixels in row-major order (runs continue across row ends) as
// alternating runs starting with background: L0 background pixels, L1
// foreground pixels, L2 background pixels, ... Each length is an unsigned
// LEB128 varint: 7 bits per byte, least significant group first, bit 7 (0x80)
// set on every byte but the last. Rules:
//   * L0 may be 0 (the mask starts with foreground); every later run is >= 1.
//   * The lengths sum to exactly W*H; the body ends with the run that reaches
//     W*H (so an all-background mask is `00 <varint W*H>`; a 0x0 mask `00 00`).
//   * Varints are minimal: a multi-byte varint whose last byte is 0x00 is
//     rejected, as is any varint whose value does not fit in 64 bits.
//
// ---- Mode 1: row-relative transitions --------------------------------------
// The body is one bit string, most significant bit of each byte first, rows in
// order, each row coded relative to the row above (the reference row; the
// reference of row 0 is an all-background row). After the last row the bit
// string is padded with 0 bits to a whole byte. A mask with W == 0 or H == 0
// has an empty body.
//
// Coding a row. Let R be the reference row's transitions and C the current
// row's, each followed by the sentinel W. The coder keeps a0, the position
// reached so far (a0 = -1 at the start of a row, meaning "before column 0"),
// and c, the colour of the current row just left of a0's next change
// (background at the start of the row). Define
//   a1 = first element of C greater than a0 (W if none),
//   a2 = the element of C after a1 (W if a1 == W),
//   b1 = first element of R greater than a0 whose index parity is c (0 for
//        background, 1 for foreground), i.e. the next reference transition
//        that changes colour c to the other colour (W if none),
//   b2 = the element of R after b1 (W if b1 == W).
// Repeat until a0 == W, emitting one code per step:
//   code        bits      meaning (what the decoder does)
//   V0          1         a1 = b1;      a0 = a1, c flips
//   VR1 / VL1   011 / 010 a1 = b1+1 / b1-1; a0 = a1, c flips
//   VR2 / VL2   000011 / 000010   a1 = b1+2 / b1-2; a0 = a1, c flips
//   VR3 / VL3   0000011 / 0000010 a1 = b1+3 / b1-3; a0 = a1, c flips
//   P (pass)    0001      a0 = b2 (requires b2 < W); c unchanged
//   H (horiz.)  001 n1 [n2]  see below; a0 = a2; c unchanged
// A vertical code must give a0 < a1 <= W; a1 == W ends the row (a1 < W adds
// transition a1 to C).
// H codes the run of colour c from a0 (0 if a0 == -1) to a1 and the run of
// the other colour from a1 to a2, as exp-Golomb order-0 numbers n1 and n2:
//   a1 = max(a0, 0) + n1 + (a0 == -1 ? 0 : 1)     (must be <= W)
//   if a1 < W:  a2 = a1 + n2 + 1                  (must be <= W)
//   if a1 == W: n2 is absent and the row ends.
// Transitions a1 and a2 that are < W join C.
// Exp-Golomb order 0 of n >= 0: k zero bits, then the k+1 bits of n+1 (whose
// top bit is 1), where k = floor(log2(n+1)); 0 -> "1", 1 -> "010", 2 -> "011",
// 3 -> "00100". At most 31 leading zeros are accepted.
// A code starting with six 0 bits is invalid (reserved) and rejected.
// Any sequence of codes satisfying these rules decodes; the encoder emits, at
// each step: P if b2 < a1, else the V code if |a1 - b1| <= 3, else H.
//
// ============================================================================
// Decoding untrusted bytes
// ============================================================================
// decode_* validate everything: an empty input, an unknown mode byte, a
// truncated body, an overlong varint or exp-Golomb code, an invalid code, a
// run or transition that overflows its row or the image, a pass with no
// reference transition left, nonzero padding bits and trailing bytes are all
// reported as a Status naming the problem and the byte offset (from the start
// of `bytes`, mode byte = offset 0). They never read outside `bytes` nor write
// outside the W x H (or dst) area of `out`; on failure `out` may have been
// partly written.
//
// A mask decoded with the wrong size: in mode 0 any wrong pixel count W*H is
// always rejected; in mode 1 a wrong height is always rejected (every row
// costs at least one 1 bit, and 0 padding cannot form a row), a wrong width
// usually but not always. Mode 0 cannot tell W x H from another shape with the
// same pixel count; the sizes travel beside the bytes for that reason.
//
// Output pixel values: background 0, foreground `foreground` (default 1, the
// value the POM solver wants; pass 255 for a displayable mask).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::rle {

// Mode byte values; `automatic` is an encoder choice, never written.
enum class Mode : std::uint8_t {
  plain_runs = 0,
  row_relative = 1,
  automatic = 0xff,  // encode both, keep the smaller (ties: row_relative)
};

// Encodes the width x height mask whose row y starts at pixels + y * stride
// (stride in bytes, >= width). Nonzero bytes are foreground.
// Preconditions (std::invalid_argument otherwise): width >= 0, height >= 0,
// stride >= width, pixels != nullptr unless width * height == 0.
std::vector<std::uint8_t> encode_mask(const std::uint8_t* pixels, int width, int height,
                                      std::ptrdiff_t stride, Mode mode = Mode::automatic);

// Decodes `bytes` as a width x height mask into out (row y at out + y * out_stride,
// out_stride >= width). Writes 0 and `foreground`.
Status decode_mask(std::span<const std::uint8_t> bytes, int width, int height, std::uint8_t* out,
                   std::ptrdiff_t out_stride, std::uint8_t foreground = 1);

// Decodes `bytes` (a src_width x src_height mask) straight into a dst_width x
// dst_height mask by nearest-neighbour sampling, without building the full-size
// mask. Destination pixel (x, y) takes source pixel
//   (floor(x * src_width / dst_width), floor(y * src_height / dst_height))
// in exact integer arithmetic: the rule of cv::resize(..., INTER_NEAREST).
// Validation is the same as decode_mask (every row is decoded). A nonzero
// destination dimension with a zero source dimension is rejected.
Status decode_mask_resized(std::span<const std::uint8_t> bytes, int src_width, int src_height,
                           int dst_width, int dst_height, std::uint8_t* out,
                           std::ptrdiff_t out_stride, std::uint8_t foreground = 1);

// The mode an encoded mask uses, or an error for an empty input / unknown mode.
Result<Mode> encoded_mode(std::span<const std::uint8_t> bytes);

}  // namespace pomnet::rle
