// cv::Mat adapter for pomnet RLE.
#include "pomnet/rle_cv.hpp"

#include <string>

namespace pomnet::rle {

Result<std::vector<std::uint8_t>> encode_mat(const cv::Mat& mask, Mode mode) {
  if (mask.type() != CV_8UC1 || mask.dims > 2) {
    return Status::error("rle: encode_mat needs a 2-D CV_8UC1 mask, got type " +
                         std::to_string(mask.type()) + " with " + std::to_string(mask.dims) +
                         " dimension(s)");
  }
  if (mask.empty()) return encode_mask(nullptr, 0, 0, 0, mode);
  return encode_mask(mask.ptr<std::uint8_t>(0), mask.cols, mask.rows,
                     static_cast<std::ptrdiff_t>(mask.step[0]), mode);
}

Result<cv::Mat> decode_mat(std::span<const std::uint8_t> bytes, int width, int height,
                           std::uint8_t foreground) {
  if (width < 0 || height < 0) {
    return Status::error("rle: negative mask size " + std::to_string(width) + "x" +
                         std::to_string(height));
  }
  cv::Mat out(height, width, CV_8UC1);
  Status s = decode_mask(bytes, width, height, out.data, static_cast<std::ptrdiff_t>(out.step[0]),
                         foreground);
  if (!s) return s;
  return out;
}

Result<cv::Mat> decode_mat_resized(std::span<const std::uint8_t> bytes, int src_width,
                                   int src_height, cv::Size dst_size, std::uint8_t foreground) {
  if (dst_size.width < 0 || dst_size.height < 0) {
    return Status::error("rle: negative destination size " + std::to_string(dst_size.width) +
                         "x" + std::to_string(dst_size.height));
  }
  cv::Mat out(dst_size, CV_8UC1);
  Status s = decode_mask_resized(bytes, src_width, src_height, dst_size.width, dst_size.height,
                                 out.data, static_cast<std::ptrdiff_t>(out.step[0]), foreground);
  if (!s) return s;
  return out;
}

}  // namespace pomnet::rle
