#pragma once
// cv::Mat adapter for pomnet RLE (pomnet/rle.hpp documents the byte format).
// Target pomnet::rle_cv; the codec itself (pomnet::rle) has no OpenCV in it.

#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pomnet/rle.hpp"
#include "pomnet/status.hpp"

namespace pomnet::rle {

// Encodes a CV_8UC1 mask (nonzero = foreground; any step, ROIs included).
// An error for any other type.
Result<std::vector<std::uint8_t>> encode_mat(const cv::Mat& mask, Mode mode = Mode::automatic);

// Decodes into a new width x height CV_8UC1 Mat of 0 / foreground.
Result<cv::Mat> decode_mat(std::span<const std::uint8_t> bytes, int width, int height,
                           std::uint8_t foreground = 1);

// Decodes a src_width x src_height mask into a new dst-sized CV_8UC1 Mat by
// nearest-neighbour sampling (same pixels as cv::resize(INTER_NEAREST) of the
// full-size decode; see decode_mask_resized).
Result<cv::Mat> decode_mat_resized(std::span<const std::uint8_t> bytes, int src_width,
                                   int src_height, cv::Size dst_size, std::uint8_t foreground = 1);

}  // namespace pomnet::rle
