// The median ground-truth disparity of the Middlebury Aloe pair inside a few
// cv::Rect boxes, through the OpenCV adapter, converted to depth.
//
//   opencv_box_depth /usr/share/doc/opencv-doc/examples/data/aloeGT.png
//
// Exits non-zero if a median differs from a brute-force sort of the same pixels.
#include <rangefuse/box_depth.hpp>
#include <rangefuse/opencv.hpp>
#include <rangefuse/ranging.hpp>

#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace {

double brute_force_median(const cv::Mat& disparity, const cv::Rect& rect) {
  std::vector<double> values;
  const cv::Mat roi = disparity(rect & cv::Rect(0, 0, disparity.cols, disparity.rows));
  for (int r = 0; r < roi.rows; ++r) {
    for (int c = 0; c < roi.cols; ++c) {
      if (roi.at<std::uint8_t>(r, c) > 0) values.push_back(roi.at<std::uint8_t>(r, c));
    }
  }
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s aloeGT.png\n", argv[0]);
    return 2;
  }
  const cv::Mat disparity = cv::imread(argv[1], cv::IMREAD_UNCHANGED);
  const auto view = rangefuse::view_of<std::uint8_t>(disparity);
  if (!view.ok()) {
    std::fprintf(stderr, "%s: %s\n", argv[1], rangefuse::status_message(view.status));
    return 2;
  }
  const std::vector<cv::Rect> rects = {{400, 300, 200, 300}, {100, 700, 250, 250}, {900, 100, 300, 400}};
  std::vector<rangefuse::Box<double>> boxes;
  for (const cv::Rect& rect : rects) boxes.push_back(rangefuse::box_of(rect));
  rangefuse::BoxDepthOptions options;  // median, zeros (unknown disparity) excluded
  const auto need = rangefuse::box_depth_scratch_size<std::uint8_t>(0, options);
  std::vector<std::uint32_t> histogram(need.counts);
  std::vector<rangefuse::DepthValue> medians(boxes.size());
  const rangefuse::BoxDepthScratch<std::uint8_t> scratch{nullptr, 0, histogram.data(), histogram.size()};
  if (rangefuse::box_depth(view.value, boxes.data(), boxes.size(), options, scratch, medians.data()) !=
      rangefuse::Status::ok) {
    return 1;
  }
  constexpr double focal_px = 3740.0, baseline_m = 0.160;  // Middlebury 2006 rig
  int status = 0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const double depth = rangefuse::depth_from_disparity(medians[i].value, focal_px, baseline_m);
    std::printf("box %zu: median disparity %.1f px over %zu pixels -> depth %.2f m\n", i, medians[i].value,
                medians[i].count, depth);
    if (medians[i].value != brute_force_median(disparity, rects[i])) status = 1;
  }
  return status;
}
