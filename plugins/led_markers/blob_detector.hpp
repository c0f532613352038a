// Bright-blob detection: threshold, connected components, intensity-weighted centroids, gates.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace osprey::led_markers {

struct Blob {
  double u = 0, v = 0;    ///< intensity-weighted centroid, distorted pixel coordinates
  double area = 0;        ///< pixels above the threshold
  double flux = 0;        ///< sum of (intensity - floor) over them
  double elongation = 1;  ///< sqrt of the ratio of the principal second moments
};

struct BlobOptions {
  int threshold = 40;           ///< [DN]: a pixel belongs to a blob at or above this
  double floor_fraction = 0.5;  ///< centroid weights are intensity - floor_fraction * threshold
  int min_area = 2;             ///< [px]
  int max_area = 1500;          ///< [px]
  double max_elongation = 6.0;  ///< motion blur stretches a blob; lines and edges are longer
  double min_fill = 0.25;       ///< area / bounding-box area
  int max_blobs = 12;           ///< the brightest are kept
};

/// Reusable buffers, so that a frame does not allocate once they have grown.
struct BlobWorkspace {
  cv::Mat gray, binary, labels, stats, centroids;
};

/// Blobs of `image` (CV_8UC1, or CV_8UC3 BGR: converted to grey), brightest first. Also returns
/// how many components passed the gates before the max_blobs cut.
int detect_blobs(const cv::Mat& image, const BlobOptions& options, BlobWorkspace& ws, std::vector<Blob>& blobs);

}  // namespace osprey::led_markers
