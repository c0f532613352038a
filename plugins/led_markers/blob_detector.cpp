#include "blob_detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace osprey::led_markers {

int detect_blobs(const cv::Mat& image, const BlobOptions& o, BlobWorkspace& ws, std::vector<Blob>& blobs) {
  blobs.clear();
  const cv::Mat* gray = &image;
  if (image.channels() == 3) {
    cv::cvtColor(image, ws.gray, cv::COLOR_BGR2GRAY);
    gray = &ws.gray;
  } else if (image.channels() == 4) {
    cv::cvtColor(image, ws.gray, cv::COLOR_BGRA2GRAY);
    gray = &ws.gray;
  }
  cv::threshold(*gray, ws.binary, o.threshold - 1, 255, cv::THRESH_BINARY);
  // Label only the bands of rows that hold bright pixels (LED frames are mostly dark), each in
  // its bounding box.
  const cv::Rect all = cv::boundingRect(ws.binary);
  const double floor = o.floor_fraction * o.threshold;
  int passed = 0;
  const int rows = all.y + all.height;
  auto bright = [&](int r) { return cv::countNonZero(ws.binary.row(r).colRange(all.x, all.x + all.width)) > 0; };
  for (int r0 = all.y; r0 < rows;) {
    if (!bright(r0)) {
      ++r0;
      continue;
    }
    int r1 = r0;
    while (r1 + 1 < rows && bright(r1 + 1)) ++r1;
    const cv::Rect band_rows(0, r0, ws.binary.cols, r1 - r0 + 1);
    const cv::Rect cols = cv::boundingRect(ws.binary(band_rows));
    const cv::Rect roi(cols.x, r0, cols.width, r1 - r0 + 1);
    r0 = r1 + 1;
    const cv::Mat binary = ws.binary(roi);
    const cv::Mat grey = (*gray)(roi);
    const int n = cv::connectedComponentsWithStats(binary, ws.labels, ws.stats, ws.centroids, 8, CV_32S);
    for (int c = 1; c < n; ++c) {
      const int* s = ws.stats.ptr<int>(c);
      const int area = s[cv::CC_STAT_AREA];
      if (area < o.min_area || area > o.max_area) continue;
      const int x0 = s[cv::CC_STAT_LEFT], y0 = s[cv::CC_STAT_TOP], w = s[cv::CC_STAT_WIDTH], h = s[cv::CC_STAT_HEIGHT];
      if (static_cast<double>(area) < o.min_fill * w * h) continue;
      // A blob cut by the image border has a biased centroid.
      if (roi.x + x0 == 0 || roi.y + y0 == 0 || roi.x + x0 + w == gray->cols || roi.y + y0 + h == gray->rows) continue;
      // Intensity-weighted first and second moments over the component's pixels.
      double sw = 0, su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
      for (int y = y0; y < y0 + h; ++y) {
        const int* lab = ws.labels.ptr<int>(y);
        const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
        for (int x = x0; x < x0 + w; ++x) {
          if (lab[x] != c) continue;
          const double wgt = row[x] - floor;
          const double dx = x - x0, dy = y - y0;
          sw += wgt;
          su += wgt * dx;
          sv += wgt * dy;
          suu += wgt * dx * dx;
          svv += wgt * dy * dy;
          suv += wgt * dx * dy;
        }
      }
      if (!(sw > 0)) continue;
      const double mu = su / sw, mv = sv / sw;
      const double cuu = suu / sw - mu * mu + 1.0 / 12, cvv = svv / sw - mv * mv + 1.0 / 12, cuv = suv / sw - mu * mv;
      const double mean = 0.5 * (cuu + cvv), dev = std::sqrt(0.25 * (cuu - cvv) * (cuu - cvv) + cuv * cuv);
      const double l1 = mean + dev, l2 = std::max(mean - dev, 1e-9);
      Blob b;
      b.u = roi.x + x0 + mu;
      b.v = roi.y + y0 + mv;
      b.elongation = std::sqrt(l1 / l2);
      if (b.elongation > o.max_elongation) continue;
      b.area = area;
      b.flux = sw;
      ++passed;
      blobs.push_back(b);
    }
  }
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) { return a.flux > b.flux; });
  if (static_cast<int>(blobs.size()) > o.max_blobs) blobs.resize(static_cast<std::size_t>(o.max_blobs));
  return passed;
}

}  // namespace osprey::led_markers
