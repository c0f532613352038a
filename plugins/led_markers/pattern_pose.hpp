// Which blob is which LED, and the object's pose from them.
//
// Correspondence: hypothesise and verify, exhaustively over minimal sets instead of randomly.
// The LEDs are seen from their front side, so an affine map from their frontal coordinates (the
// plane normal to their mean facing direction) to the image approximates the projection of the
// whole pattern. Every ordered blob triple against every model triple of matching orientation
// gives such a map (3 points fix an affine map); it predicts where the other LEDs are, and each
// LED predicted near a blob is a vote. Hypotheses with at least one vote (4 correspondences),
// best first, are verified with full perspective: PnP (SQPnP, EPnP or IPPE) on their
// correspondences, then every LED that faces the camera is matched to the nearest blob within
// match_radius_px, Levenberg-Marquardt refinement on all matches, once more. The pose with most
// LEDs, then least RMS reprojection error, wins if it passes the error gate and no other verified
// pose, far from it, explains as many LEDs (that would be a guess, not a measurement).
//
// Covariance: sigma^2 (J^T J)^-1 with J the Jacobian of the reprojected LED pixels with respect to
// xi = (omega, nu) (object rotated by exp(hat(omega)) about its origin and moved by nu, camera
// axes), sigma^2 the residual variance (sum of squares / (2 n - 6)), at least pixel_noise_px^2.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "osprey/geometry/lie.hpp"
#include "osprey/vision/marker_set.hpp"

namespace osprey::led_markers {

enum class PnpMethod { kSqpnp, kEpnp, kIppe, kIterative };

struct PoseOptions {
  double affine_tolerance = 0.4;           ///< hypothesis vote radius, fraction of the pattern's image radius
  double match_radius_px = 3.0;            ///< verification: a projected LED matches a blob this close
  double max_reprojection_error_px = 1.0;  ///< RMS gate
  int min_markers = 4;
  /// LEDs the pose says are visible (facing the camera, inside the image) but no blob matches:
  /// occlusion explains a few, a wrong pose many.
  int max_missing_markers = 1;
  int max_candidates = 10;      ///< hypotheses verified per frame
  double pixel_noise_px = 0.1;  ///< floor of the centroid noise in the covariance
  PnpMethod method = PnpMethod::kSqpnp;
  /// Two accepted poses further apart than this are distinct (ambiguity check).
  double distinct_angle_rad = 0.05;
  double distinct_distance_fraction = 0.03;  ///< of the range
};

struct PoseResult {
  bool found = false;
  bool ambiguous = false;  ///< two distinct poses explained the blobs equally well
  geometry::Pose pose;     ///< object in camera
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double rms_px = 0.0;
  int markers_used = 0;
  std::vector<int> blob_of_led;  ///< per LED: the blob index, or -1
  int hypotheses = 0;            ///< with at least one vote
  int verified = 0;
};

class PatternPoseSolver {
 public:
  PatternPoseSolver(const MarkerSet& markers, const PoseOptions& options);

  /// `pixels`: blob centroids undistorted to ideal pinhole pixel coordinates (camera matrix K);
  /// `width` x `height`: the image, for which LEDs a pose predicts visible.
  PoseResult solve(const std::vector<Eigen::Vector2d>& pixels, const Eigen::Matrix3d& K, int width, int height);

  /// True when every LED lies in one plane (IPPE applies).
  bool coplanar() const { return coplanar_; }

 private:
  struct Triple {
    int i, j, k;
    Eigen::Matrix2d inverse;  ///< of [m_j - m_i, m_k - m_i]
    bool positive;            ///< det > 0
  };
  struct Candidate {
    std::vector<std::pair<int, int>> pairs;  ///< (led, blob), sorted by led
    int votes = 0;                           ///< LEDs predicted within the tolerance of a blob
    int tight_votes = 0;                     ///< within a third of it
    double residual = 0.0;
  };
  struct Verified {
    geometry::Pose pose;
    std::vector<int> blob_of_led;
    int count = 0;
    int missing = 0;
    double rms = 0.0;
    double sse = 0.0;
  };

  bool verify(const Candidate& c, const std::vector<Eigen::Vector2d>& pixels, const Eigen::Matrix3d& K, int width,
              int height, Verified& out) const;
  int match(const geometry::Pose& pose, const std::vector<Eigen::Vector2d>& pixels, const Eigen::Matrix3d& K,
            std::vector<int>& blob_of_led, double radius) const;

  MarkerSet markers_;
  PoseOptions options_;
  std::vector<Eigen::Vector2d> frontal_;  ///< LED coordinates in the frontal plane
  std::vector<Triple> triples_;
  double radius_ = 0.0;
  double cos_visible_ = 0.0;
  bool coplanar_ = false;
  std::vector<Candidate> candidates_;  // reused across frames
};

}  // namespace osprey::led_markers
