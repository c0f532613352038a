// led_markers on synthetic images with known poses (osprey::vision renders them): accuracy by
// range, robustness (occluded LED, distractor lights, reflections, motion blur: correct or not
// found, never a confident wrong pose), and the marker-set and calibration loaders' errors.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cstdio>
#include <numbers>

#include "osprey/value.hpp"
#include "test_support.hpp"
#include "vision_test_support.hpp"

namespace osprey::test {
namespace {

using led_markers::BackgroundLight;
using led_markers::Capsule;
using led_markers::MarkerSet;
using led_markers::RenderOptions;
using led_markers::SceneSample;

struct Fixture {
  CameraModel camera = load_camera_model(default_camera_file());
  MarkerSet markers = led_markers::load_marker_set(default_markers_file());
  LedMarkersPlugin plugin;
  RenderOptions options;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

struct Outcome {
  bool found = false;
  double position_error = 0, angle_error_deg = 0, rms = 0;
  int used = 0;
  msg::Detection detection;
};

Outcome detect(const std::vector<SceneSample>& samples, const geometry::Pose& truth, std::mt19937_64& rng,
               const RenderOptions* options = nullptr) {
  Fixture& f = fixture();
  const cv::Mat image = led_markers::render_frame(f.markers, f.camera, samples, options ? *options : f.options, rng);
  Outcome o;
  o.detection = f.plugin->detect(make_frame(image, f.camera));
  o.found = o.detection.found;
  if (o.found) {
    o.position_error = (o.detection.position_camera - truth.p).norm();
    o.angle_error_deg = angle_deg(rotation_of(o.detection.orientation_camera), truth.R);
    o.rms = o.detection.reprojection_error_px;
    o.used = o.detection.markers_used;
  }
  return o;
}

/// Position bound: 1 cm at 1 m, scaling with range; orientation: 1 degree.
double position_bound(double range) { return 0.01 * std::max(range, 0.5); }

TEST(VisionLedMarkers, AccuracyByRange) {
  std::mt19937_64 rng(7);
  std::printf("range_m  found  pos_err_mean_mm  pos_err_max_mm  ang_err_mean_deg  ang_err_max_deg  rms_px\n");
  for (double range : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0}) {
    double pos_sum = 0, pos_max = 0, ang_sum = 0, ang_max = 0, rms_sum = 0;
    int found = 0;
    const int trials = 12;
    for (int k = 0; k < trials; ++k) {
      const geometry::Pose truth = random_view(range, fixture().camera, rng);
      const Outcome o = detect({SceneSample{truth, {}, {}}}, truth, rng);
      ASSERT_TRUE(o.found) << "range " << range << " trial " << k;
      ++found;
      EXPECT_LE(o.position_error, position_bound(range)) << "range " << range << " trial " << k;
      EXPECT_LE(o.angle_error_deg, 1.0) << "range " << range << " trial " << k;
      EXPECT_EQ(o.used, 6) << "every LED is visible";
      pos_sum += o.position_error;
      pos_max = std::max(pos_max, o.position_error);
      ang_sum += o.angle_error_deg;
      ang_max = std::max(ang_max, o.angle_error_deg);
      rms_sum += o.rms;
    }
    std::printf("%7.1f  %2d/%2d  %15.2f  %14.2f  %16.3f  %15.3f  %6.3f\n", range, found, trials, 1e3 * pos_sum / trials,
                1e3 * pos_max, ang_sum / trials, ang_max, rms_sum / trials);
  }
}

TEST(VisionLedMarkers, CovarianceMatchesTheErrors) {
  // Normalised estimation error squared over many views: near its 6 dof (a consistent filter
  // input), not orders of magnitude off in either direction.
  std::mt19937_64 rng(11);
  double nees = 0;
  const int trials = 30;
  for (int k = 0; k < trials; ++k) {
    const geometry::Pose truth = random_view(1.5, fixture().camera, rng);
    const Outcome o = detect({SceneSample{truth, {}, {}}}, truth, rng);
    ASSERT_TRUE(o.found);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = geometry::so3_log(truth.R * rotation_of(o.detection.orientation_camera).transpose());
    e.tail<3>() = truth.p - o.detection.position_camera;
    nees += e.dot(o.detection.covariance_camera.ldlt().solve(e));
  }
  nees /= trials;
  std::printf("mean NEES %.2f (6 expected)\n", nees);
  EXPECT_GT(nees, 0.3);
  EXPECT_LT(nees, 60.0);
}

/// A capsule in front of LED `led` (camera frame), like an arm link crossing the view.
Capsule occluder_for(const MarkerSet& m, const geometry::Pose& g, int led) {
  const Eigen::Vector3d p = g * m.leds[static_cast<std::size_t>(led)].position;
  const Eigen::Vector3d c = 0.8 * p;
  return Capsule{c - Eigen::Vector3d(0.01, 0.0, 0.0), c + Eigen::Vector3d(0.01, 0, 0), 0.01};
}

/// A light at a pixel, at depth z (camera frame).
BackgroundLight light_at(double u, double v, double z, double relative_flux = 1.0, double radius = 0.004) {
  const CameraModel& cam = fixture().camera;
  const double x = (u - cam.camera_matrix(0, 2)) / cam.camera_matrix(0, 0) * z;
  const double y = (v - cam.camera_matrix(1, 2)) / cam.camera_matrix(1, 1) * z;
  return BackgroundLight{Eigen::Vector3d(x, y, z), radius, relative_flux};
}

struct Tally {
  int trials = 0, found = 0, wrong = 0;
};

void judge(const Outcome& o, double range, Tally& t, const std::string& what) {
  ++t.trials;
  if (!o.found) return;
  ++t.found;
  const bool right = o.position_error <= position_bound(range) && o.angle_error_deg <= 1.0;
  if (!right) {
    ++t.wrong;
    ADD_FAILURE() << what << ": confident wrong pose at range " << range << ": position error " << o.position_error
                  << " m, angle error " << o.angle_error_deg << " deg, rms " << o.rms << " px, " << o.used << " LEDs";
  }
}

TEST(VisionLedMarkers, OneLedOccluded) {
  std::mt19937_64 rng(21);
  Tally t;
  for (double range : {0.7, 1.5, 2.5}) {
    for (int k = 0; k < 8; ++k) {
      const geometry::Pose truth = random_view(range, fixture().camera, rng);
      const int led = k % 6;
      const Outcome o = detect({SceneSample{truth, {occluder_for(fixture().markers, truth, led)}, {}}}, truth, rng);
      judge(o, range, t, "one LED occluded");
      if (o.found) {
        EXPECT_EQ(o.used, 5);
      }
    }
  }
  EXPECT_EQ(t.wrong, 0);
  EXPECT_GE(t.found, t.trials * 9 / 10) << "five LEDs are enough for a pose";
}

TEST(VisionLedMarkers, TwoDistractorLights) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Tally t;
  for (double range : {0.7, 1.5, 2.5}) {
    for (int k = 0; k < 8; ++k) {
      const geometry::Pose truth = random_view(range, fixture().camera, rng);
      // Two LED-like lights: one anywhere, one close to the pattern (within its image radius).
      const Eigen::Vector3d c = truth.p;
      const double f = fixture().camera.camera_matrix(0, 0);
      const double cu = f * c.x() / c.z() + 319.5, cv = f * c.y() / c.z() + 239.5;
      const double r = f * 0.15 / c.z();
      const std::vector<BackgroundLight> lights{
          light_at(40 + 560 * u01(rng), 40 + 400 * u01(rng), 1 + 3 * u01(rng), 1.0, 0.0025),
          light_at(cu + r * (2 * u01(rng) - 1), cv + r * (2 * u01(rng) - 1), range * (0.9 + 0.3 * u01(rng)), 1.0,
                   0.0025)};
      const Outcome o = detect({SceneSample{truth, {}, lights}}, truth, rng);
      judge(o, range, t, "two distractors");
    }
  }
  EXPECT_EQ(t.wrong, 0);
  EXPECT_GE(t.found, t.trials * 9 / 10);
}

TEST(VisionLedMarkers, OccludedLedAndDistractorsAndReflections) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  RenderOptions options = fixture().options;
  options.reflection_gain = 0.35;     // a glossy stand top below the LEDs
  options.reflection_offset = -0.12;  // z = -0.12 in the object frame
  Tally t;
  for (double range : {0.8, 1.6, 2.4}) {
    for (int k = 0; k < 8; ++k) {
      const geometry::Pose truth = random_view(range, fixture().camera, rng);
      const std::vector<BackgroundLight> lights{light_at(40 + 560 * u01(rng), 40 + 400 * u01(rng), 2.0, 1.0, 0.003),
                                                light_at(40 + 560 * u01(rng), 40 + 400 * u01(rng), 3.0, 1.0, 0.003)};
      const Outcome o = detect({SceneSample{truth, {occluder_for(fixture().markers, truth, (k + 2) % 6)}, lights}},
                               truth, rng, &options);
      judge(o, range, t, "occlusion + distractors + reflections");
    }
  }
  EXPECT_EQ(t.wrong, 0);
  // Up to 12 blobs near the pattern: the hypothesis budget (max_hypotheses) runs out in some
  // close views, which then give "not found"; more than half still give the pose.
  EXPECT_GE(t.found, t.trials / 2);
}

TEST(VisionLedMarkers, MotionBlur) {
  // The camera moves during an 8 ms exposure (a vehicle flying at 1 m/s, turning at 1 rad/s):
  // the blobs smear; the centroids are the LEDs at mid-exposure, the frame's stamp.
  std::mt19937_64 rng(51);
  RenderOptions options = fixture().options;
  options.exposure_s = 0.008;  // 4x the default: the smeared LEDs stay above the threshold
  Tally t;
  for (double range : {0.8, 1.5, 2.5}) {
    for (int k = 0; k < 8; ++k) {
      const geometry::Pose mid = random_view(range, fixture().camera, rng);
      const Eigen::Vector3d velocity(1.0, 0.3, 0.0);  // camera frame [m/s]
      const Eigen::Vector3d angular(0.0, 1.0, 0.2);   // [rad/s]
      std::vector<SceneSample> samples;
      const int n = 9;
      for (int s = 0; s < n; ++s) {
        const double dt = options.exposure_s * (static_cast<double>(s) / (n - 1) - 0.5);
        geometry::Pose g = mid;
        g.R = geometry::so3_exp(angular * dt) * mid.R;
        g.p = geometry::so3_exp(angular * dt) * mid.p + velocity * dt;
        samples.push_back(SceneSample{g, {}, {}});
      }
      const Outcome o = detect(samples, mid, rng, &options);
      judge(o, range, t, "motion blur");
    }
  }
  EXPECT_EQ(t.wrong, 0);
  EXPECT_GE(t.found, t.trials * 9 / 10);
}

TEST(VisionLedMarkers, LightsWithoutTheObjectAreNotFound) {
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    std::vector<BackgroundLight> lights;
    const int n = 4 + k % 8;
    for (int i = 0; i < n; ++i)
      lights.push_back(light_at(30 + 580 * u01(rng), 30 + 420 * u01(rng), 1 + 2 * u01(rng), 1.0, 0.0025));
    geometry::Pose away;
    away.p = Eigen::Vector3d(0, 0, -5);  // behind the camera
    const Outcome o = detect({SceneSample{away, {}, lights}}, away, rng);
    EXPECT_FALSE(o.found) << n << " random lights gave a pose with " << o.used << " LEDs, rms " << o.rms;
  }
}

TEST(VisionLedMarkers, TwoLedsMissingIsStillAPoseOrNothing) {
  std::mt19937_64 rng(71);
  Tally t;
  for (int k = 0; k < 12; ++k) {
    const double range = 0.8 + 0.15 * k;
    const geometry::Pose truth = random_view(range, fixture().camera, rng);
    const MarkerSet& m = fixture().markers;
    const Outcome o = detect(
        {SceneSample{truth, {occluder_for(m, truth, k % 6), occluder_for(m, truth, (k + 3) % 6)}, {}}}, truth, rng);
    judge(o, range, t, "two LEDs occluded");
  }
  EXPECT_EQ(t.wrong, 0);
}

TEST(VisionLedMarkers, EmptyImageIsNotFound) {
  const CameraModel& cam = fixture().camera;
  const cv::Mat black(cam.height, cam.width, CV_8UC1, cv::Scalar(10));
  const msg::Detection d = fixture().plugin->detect(make_frame(black, cam));
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.status, msg::DetectionStatus::kNotFound);
  EXPECT_EQ(d.blobs, 0);
}

TEST(VisionLedMarkers, FrameErrorsAreInputErrors) {
  const CameraModel& cam = fixture().camera;
  EXPECT_THROW(fixture().plugin->detect(make_frame(cv::Mat(), cam)), InputError);
  EXPECT_THROW(fixture().plugin->detect(make_frame(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), cam)), InputError);
  EXPECT_THROW(fixture().plugin->detect(make_frame(cv::Mat(cam.height, cam.width, CV_32F, cv::Scalar(0)), cam)),
               InputError);
}

// ---- Loaders (the invalid marker sets and calibrations: tests/invalid/markers, cameras) --------

TEST(VisionMarkerSet, DefaultFileLoads) {
  const MarkerSet& m = fixture().markers;
  EXPECT_EQ(m.name, "paper_bottle");
  EXPECT_EQ(m.leds.size(), 6u);
  EXPECT_GT(m.min_separation(), 0.03);
  EXPECT_NEAR(m.leds[0].normal.x(), 1.0, 1e-12);
}

const char* kCalibration = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ 0.1, -0.05, 0., 0., 0. ]
)";

TEST(VisionCalibration, ReadsOpenCvFormat) {
  TempDir dir;
  const CameraModel m = load_camera_model(dir.write("calib.yaml", kCalibration));
  EXPECT_EQ(m.width, 640);
  EXPECT_EQ(m.height, 480);
  EXPECT_DOUBLE_EQ(m.camera_matrix(0, 0), 500.0);
  EXPECT_DOUBLE_EQ(m.camera_matrix(1, 2), 240.0);
  ASSERT_EQ(m.distortion.size(), 5);
  EXPECT_DOUBLE_EQ(m.distortion[1], -0.05);
}

}  // namespace
}  // namespace osprey::test
