#include "osprey/vision/led_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace osprey::led_markers {
namespace {

/// A Gaussian spot to splat: centre, sigma, integrated flux.
struct Spot {
  double u, v, sigma, flux;
};

void splat(cv::Mat& acc, const Spot& s) {
  if (!(s.flux > 0) || !(s.sigma > 0)) return;
  const double reach = 4.0 * s.sigma;
  const int u0 = std::max(0, static_cast<int>(std::floor(s.u - reach)));
  const int u1 = std::min(acc.cols - 1, static_cast<int>(std::ceil(s.u + reach)));
  const int v0 = std::max(0, static_cast<int>(std::floor(s.v - reach)));
  const int v1 = std::min(acc.rows - 1, static_cast<int>(std::ceil(s.v + reach)));
  const double peak = s.flux / (2.0 * std::numbers::pi * s.sigma * s.sigma);
  const double k = -0.5 / (s.sigma * s.sigma);
  for (int v = v0; v <= v1; ++v) {
    float* row = acc.ptr<float>(v);
    const double dv2 = (v - s.v) * (v - s.v);
    for (int u = u0; u <= u1; ++u) {
      const double du = u - s.u;
      row[u] += static_cast<float>(peak * std::exp(k * (du * du + dv2)));
    }
  }
}

/// Distorted pixel of a camera-frame point (OpenCV's model).
Eigen::Vector2d project(const CameraModel& camera, const Eigen::Vector3d& p) {
  std::vector<cv::Point3d> in{cv::Point3d(p.x(), p.y(), p.z())};
  std::vector<cv::Point2d> out;
  cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera.cv_camera_matrix(), camera.cv_distortion(), out);
  return {out[0].x, out[0].y};
}

bool occluded_by(const std::vector<Capsule>& occluders, const Eigen::Vector3d& p) {
  for (const Capsule& c : occluders)
    if (segment_distance_squared(Eigen::Vector3d::Zero(), p, c.a, c.b) < c.radius * c.radius) return true;
  return false;
}

double focal(const CameraModel& camera) { return 0.5 * (camera.camera_matrix(0, 0) + camera.camera_matrix(1, 1)); }

}  // namespace

double segment_distance_squared(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                const Eigen::Vector3d& q1) {
  // Closest points p0 + s d1, q0 + t d2 with s, t in [0, 1] (minimise the squared distance).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a < 1e-18 && e < 1e-18) return r.squaredNorm();
  if (a < 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e < 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).squaredNorm();
}

cv::Mat render_frame(const MarkerSet& markers, const CameraModel& camera, const std::vector<SceneSample>& samples,
                     const RenderOptions& o, std::mt19937_64& rng) {
  cv::Mat acc(camera.height, camera.width, CV_32F, cv::Scalar(0));
  const double f = focal(camera);
  const double share = samples.empty() ? 0.0 : 1.0 / static_cast<double>(samples.size());
  const double led_radius = 0.5 * markers.led_diameter_m;
  const double cos_limit = std::cos(markers.view_half_angle_rad);
  auto led_spot = [&](const Eigen::Vector3d& pc, double cos_view, double extra_sigma, double gain) {
    const Eigen::Vector2d px = project(camera, pc);
    const double r_px = f * led_radius / pc.z();
    const double sigma = std::sqrt(o.psf_sigma_px * o.psf_sigma_px + 0.25 * r_px * r_px + extra_sigma * extra_sigma);
    const double flux = gain * o.led_flux * o.exposure_s * share * cos_view / pc.squaredNorm();
    splat(acc, Spot{px.x(), px.y(), sigma, flux});
  };
  for (const SceneSample& s : samples) {
    const Eigen::Vector3d mirror_n = o.reflection_normal.normalized();
    for (const Led& led : markers.leds) {
      const Eigen::Vector3d pc = s.object_in_camera * led.position;
      if (pc.z() < 0.02) continue;
      const double cos_view = (s.object_in_camera.R * led.normal).dot(-pc.normalized());
      if (cos_view > cos_limit && !occluded_by(s.occluders, pc)) led_spot(pc, cos_view, 0.0, 1.0);
      if (o.reflection_gain > 0) {
        // Mirror image in the plane n . x = d of the object frame (a glossy stand top, a table).
        const double dist = mirror_n.dot(led.position) - o.reflection_offset;
        if (dist <= 0) continue;  // the LED is behind the mirror
        const Eigen::Vector3d x = led.position - 2.0 * dist * mirror_n;
        const Eigen::Vector3d nx = led.normal - 2.0 * mirror_n.dot(led.normal) * mirror_n;
        const Eigen::Vector3d rc = s.object_in_camera * x;
        if (rc.z() < 0.02) continue;
        const double cos_r = (s.object_in_camera.R * nx).dot(-rc.normalized());
        if (cos_r > cos_limit && !occluded_by(s.occluders, rc))
          led_spot(rc, cos_r, o.reflection_blur_px, o.reflection_gain);
      }
    }
    for (const BackgroundLight& l : s.lights) {
      if (l.position.z() < 0.02) continue;
      const Eigen::Vector2d px = project(camera, l.position);
      const double r_px = f * l.radius_m / l.position.z();
      const double sigma = std::sqrt(o.psf_sigma_px * o.psf_sigma_px + 0.25 * r_px * r_px);
      const double flux = l.relative_flux * o.led_flux * o.exposure_s * share * (l.radius_m * l.radius_m) /
                          (led_radius * led_radius) / l.position.squaredNorm();
      splat(acc, Spot{px.x(), px.y(), sigma, flux});
    }
  }
  cv::Mat out(camera.height, camera.width, CV_8UC1);
  std::normal_distribution<float> unit(0.0f, 1.0f);
  const float read2 = static_cast<float>(o.read_noise * o.read_noise);
  const float inv_e = o.electrons_per_dn > 0 ? static_cast<float>(1.0 / o.electrons_per_dn) : 0.0f;
  const float background = static_cast<float>(o.background);
  for (int v = 0; v < acc.rows; ++v) {
    const float* a = acc.ptr<float>(v);
    std::uint8_t* row = out.ptr<std::uint8_t>(v);
    for (int u = 0; u < acc.cols; ++u) {
      const float signal = background + a[u];
      const float sd = std::sqrt(read2 + signal * inv_e);
      const float value = signal + sd * unit(rng);
      row[u] = cv::saturate_cast<std::uint8_t>(value);
    }
  }
  return out;
}

}  // namespace osprey::led_markers
