#include "pattern_pose.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

namespace osprey::led_markers {
namespace {

using geometry::Pose;

cv::Matx33d to_cv(const Eigen::Matrix3d& K) {
  cv::Matx33d k;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k(r, c) = K(r, c);
  return k;
}

Eigen::Vector2d project(const Eigen::Matrix3d& K, const Eigen::Vector3d& p) {
  return {K(0, 0) * p.x() / p.z() + K(0, 1) * p.y() / p.z() + K(0, 2), K(1, 1) * p.y() / p.z() + K(1, 2)};
}

Pose from_rvec(const cv::Vec3d& r, const cv::Vec3d& t) {
  Pose g;
  g.R = geometry::so3_exp(Eigen::Vector3d(r[0], r[1], r[2]));
  g.p = Eigen::Vector3d(t[0], t[1], t[2]);
  return g;
}

void to_rvec(const Pose& g, cv::Vec3d& r, cv::Vec3d& t) {
  const Eigen::Vector3d w = geometry::so3_log(g.R);
  r = cv::Vec3d(w.x(), w.y(), w.z());
  t = cv::Vec3d(g.p.x(), g.p.y(), g.p.z());
}

}  // namespace

PatternPoseSolver::PatternPoseSolver(const MarkerSet& markers, const PoseOptions& options)
    : markers_(markers), options_(options) {
  const std::size_t m = markers_.leds.size();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Led& l : markers_.leds) {
    n += l.normal;
    centre += l.position;
  }
  centre /= static_cast<double>(m);
  if (n.norm() < 1e-6) n = Eigen::Vector3d::UnitX();
  n.normalize();
  // Frontal plane axes with e1 x e2 = n: seen from the front, the map from (e1, e2) to (u, v)
  // (v down) reverses orientation, which the hypothesis loop relies on.
  Eigen::Vector3d e1 = n.unitOrthogonal();
  const Eigen::Vector3d e2 = n.cross(e1);
  for (const Led& l : markers_.leds) frontal_.emplace_back(e1.dot(l.position - centre), e2.dot(l.position - centre));
  radius_ = markers_.radius();
  cos_visible_ = std::cos(markers_.view_half_angle_rad);
  const double min_area = 0.01 * radius_ * radius_;
  for (int i = 0; i < static_cast<int>(m); ++i)
    for (int j = 0; j < static_cast<int>(m); ++j)
      for (int k = 0; k < static_cast<int>(m); ++k) {
        if (i == j || j == k || i == k) continue;
        Eigen::Matrix2d B;
        B.col(0) = frontal_[static_cast<std::size_t>(j)] - frontal_[static_cast<std::size_t>(i)];
        B.col(1) = frontal_[static_cast<std::size_t>(k)] - frontal_[static_cast<std::size_t>(i)];
        const double d = B.determinant();
        if (std::abs(d) < min_area) continue;  // nearly collinear in the frontal view
        triples_.push_back(Triple{i, j, k, B.inverse(), d > 0});
      }
  // Coplanar: the smallest singular value of the centred positions is tiny.
  Eigen::MatrixXd c(3, static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) c.col(static_cast<Eigen::Index>(i)) = markers_.leds[i].position - centre;
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(c).singularValues();
  coplanar_ = sv[2] < 1e-4 * sv[0];
}

int PatternPoseSolver::match(const Pose& pose, const std::vector<Eigen::Vector2d>& pixels, const Eigen::Matrix3d& K,
                             std::vector<int>& blob_of_led, double radius) const {
  const std::size_t m = markers_.leds.size();
  blob_of_led.assign(m, -1);
  // Greedy by distance over (led, blob) pairs within the radius: each blob serves one LED.
  struct Pair {
    double d2;
    int led, blob;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < m; ++i) {
    const Led& led = markers_.leds[i];
    const Eigen::Vector3d pc = pose * led.position;
    if (pc.z() <= 1e-3) continue;
    // A little slack on the view angle: the pose being verified is not exact.
    if ((pose.R * led.normal).dot(-pc.normalized()) < cos_visible_ - 0.1) continue;
    const Eigen::Vector2d px = project(K, pc);
    for (std::size_t b = 0; b < pixels.size(); ++b) {
      const double d2 = (pixels[b] - px).squaredNorm();
      if (d2 <= radius * radius) pairs.push_back(Pair{d2, static_cast<int>(i), static_cast<int>(b)});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d2 < b.d2; });
  std::vector<char> used(pixels.size(), 0);
  int count = 0;
  for (const Pair& p : pairs) {
    if (blob_of_led[static_cast<std::size_t>(p.led)] >= 0 || used[static_cast<std::size_t>(p.blob)]) continue;
    blob_of_led[static_cast<std::size_t>(p.led)] = p.blob;
    used[static_cast<std::size_t>(p.blob)] = 1;
    ++count;
  }
  return count;
}

bool PatternPoseSolver::verify(const Candidate& c, const std::vector<Eigen::Vector2d>& pixels, const Eigen::Matrix3d& K,
                               int width, int height, Verified& out) const {
  const cv::Matx33d k = to_cv(K);
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  auto gather = [&](const std::vector<std::pair<int, int>>& pairs) {
    obj.clear();
    img.clear();
    for (const auto& [led, blob] : pairs) {
      const Eigen::Vector3d& p = markers_.leds[static_cast<std::size_t>(led)].position;
      obj.emplace_back(p.x(), p.y(), p.z());
      img.emplace_back(pixels[static_cast<std::size_t>(blob)].x(), pixels[static_cast<std::size_t>(blob)].y());
    }
  };
  gather(c.pairs);
  cv::Vec3d rvec, tvec;
  try {
    int flag = cv::SOLVEPNP_SQPNP;
    if (options_.method == PnpMethod::kEpnp) flag = cv::SOLVEPNP_EPNP;
    if (options_.method == PnpMethod::kIppe && coplanar_) flag = cv::SOLVEPNP_IPPE;
    if (options_.method == PnpMethod::kIterative && (coplanar_ || obj.size() >= 6)) flag = cv::SOLVEPNP_ITERATIVE;
    if (!cv::solvePnP(obj, img, k, cv::noArray(), rvec, tvec, false, flag)) return false;
  } catch (const cv::Exception&) {
    return false;  // a degenerate hypothesis
  }
  Pose pose = from_rvec(rvec, tvec);
  if (!(pose.p.z() > 0) || !pose.p.allFinite()) return false;
  std::vector<int> blob_of_led;
  int count = 0;
  for (int round = 0; round < 2; ++round) {
    count = match(pose, pixels, K, blob_of_led, options_.match_radius_px * (round == 0 ? 2.0 : 1.0));
    if (count < std::max(4, options_.min_markers)) return false;
    std::vector<std::pair<int, int>> pairs;
    for (std::size_t i = 0; i < blob_of_led.size(); ++i)
      if (blob_of_led[i] >= 0) pairs.emplace_back(static_cast<int>(i), blob_of_led[i]);
    gather(pairs);
    to_rvec(pose, rvec, tvec);
    try {
      cv::solvePnPRefineLM(obj, img, k, cv::noArray(), rvec, tvec);
    } catch (const cv::Exception&) {
      return false;
    }
    pose = from_rvec(rvec, tvec);
    if (!(pose.p.z() > 0) || !pose.p.allFinite()) return false;
  }
  // Final matches at the refined pose must be the ones it was refined on.
  std::vector<int> final_match;
  if (const int final_count = match(pose, pixels, K, final_match, options_.match_radius_px);
      final_count != count || final_match != blob_of_led) {
    count = final_count;  // the same match at the same pose: keep it rather than run it again
    blob_of_led.swap(final_match);
    if (count < std::max(4, options_.min_markers)) return false;
  }
  // Outliers: a blob merged with another light, or a smeared pair, is matched but biased, and
  // least squares spreads its error over every LED. While the fit is worse than the centroid
  // noise explains, leave each LED out in turn; drop the one whose removal leaves the others
  // consistent (their RMS at most half), and refine without it.
  auto rms_of = [&](const Pose& g, const std::vector<int>& assignment, int skip) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < assignment.size(); ++i) {
      if (assignment[i] < 0 || static_cast<int>(i) == skip) continue;
      sum +=
          (project(K, g * markers_.leds[i].position) - pixels[static_cast<std::size_t>(assignment[i])]).squaredNorm();
      ++n;
    }
    return n > 0 ? std::sqrt(sum / n) : 0.0;
  };
  auto refine = [&](const std::vector<int>& assignment, Pose& g) {
    std::vector<std::pair<int, int>> pairs;
    for (std::size_t i = 0; i < assignment.size(); ++i)
      if (assignment[i] >= 0) pairs.emplace_back(static_cast<int>(i), assignment[i]);
    gather(pairs);
    to_rvec(g, rvec, tvec);
    try {
      cv::solvePnPRefineLM(obj, img, k, cv::noArray(), rvec, tvec);
    } catch (const cv::Exception&) {
      return false;
    }
    g = from_rvec(rvec, tvec);
    return g.p.allFinite() && g.p.z() > 0;
  };
  while (count > std::max(4, options_.min_markers)) {
    const double rms = rms_of(pose, blob_of_led, -1);
    if (rms <= 2.0 * options_.pixel_noise_px) break;
    int best = -1;
    double best_rms = rms;
    Pose best_pose = pose;
    for (std::size_t i = 0; i < blob_of_led.size(); ++i) {
      if (blob_of_led[i] < 0) continue;
      std::vector<int> without = blob_of_led;
      without[i] = -1;
      Pose g = pose;
      if (!refine(without, g)) continue;
      const double r = rms_of(g, without, -1);
      if (r < best_rms) {
        best_rms = r;
        best = static_cast<int>(i);
        best_pose = g;
      }
    }
    if (best < 0 || best_rms > 0.5 * rms) break;
    blob_of_led[static_cast<std::size_t>(best)] = -1;
    --count;
    pose = best_pose;
  }
  double sse = 0;
  int missing = 0;
  for (std::size_t i = 0; i < blob_of_led.size(); ++i) {
    const Eigen::Vector3d pc = pose * markers_.leds[i].position;
    const bool facing = pc.z() > 1e-3 && (pose.R * markers_.leds[i].normal).dot(-pc.normalized()) >= cos_visible_;
    if (blob_of_led[i] < 0) {
      if (!facing) continue;  // (a rejected outlier faces the camera and is inside the image)
      const Eigen::Vector2d px = project(K, pc);
      if (px.x() >= 0 && px.y() >= 0 && px.x() <= width - 1 && px.y() <= height - 1) ++missing;
      continue;
    }
    if (!facing) return false;  // a matched LED must face the camera at the refined pose
    sse += (project(K, pc) - pixels[static_cast<std::size_t>(blob_of_led[i])]).squaredNorm();
  }
  out.missing = missing;  // includes the rejected outliers: their LED has no usable blob
  out.pose = pose;
  out.blob_of_led = std::move(blob_of_led);
  out.count = count;
  out.sse = sse;
  out.rms = std::sqrt(sse / count);
  return true;
}

PoseResult PatternPoseSolver::solve(const std::vector<Eigen::Vector2d>& pixels, const Eigen::Matrix3d& K, int width,
                                    int height) {
  PoseResult result;
  const int nb = static_cast<int>(pixels.size());
  const int m = static_cast<int>(markers_.leds.size());
  result.blob_of_led.assign(static_cast<std::size_t>(m), -1);
  if (nb < std::max(4, options_.min_markers)) return result;

  candidates_.clear();
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < nb; ++a)
    for (int b = a + 1; b < nb; ++b)
      for (int c = b + 1; c < nb; ++c) {
        const Eigen::Vector2d& xa = pixels[static_cast<std::size_t>(a)];
        Eigen::Matrix2d Bi;
        Bi.col(0) = pixels[static_cast<std::size_t>(b)] - xa;
        Bi.col(1) = pixels[static_cast<std::size_t>(c)] - xa;
        const double d = Bi.determinant();
        if (std::abs(d) < 4.0) continue;  // collinear blobs fix no affine map
        for (const Triple& t : triples_) {
          if (t.positive == (d > 0)) continue;  // the front view reverses orientation
          const Eigen::Matrix2d A = Bi * t.inverse;
          // Singular values of A: strong anisotropy means a view beyond any LED's view angle.
          const double fro2 = A.squaredNorm(), det = std::abs(A.determinant());
          const double disc = std::sqrt(std::max(0.0, fro2 * fro2 - 4 * det * det));
          const double s1 = std::sqrt(0.5 * (fro2 + disc)), s2 = std::sqrt(std::max(0.0, 0.5 * (fro2 - disc)));
          if (s2 < 0.15 * s1) continue;
          const double tol = options_.affine_tolerance * s1 * radius_ + 1.5;
          const Eigen::Vector2d& mi = frontal_[static_cast<std::size_t>(t.i)];
          const double tight = 0.35 * tol;
          int votes = 0, tight_votes = 0;
          double residual = 0;
          pairs.clear();
          pairs.emplace_back(t.i, a);
          pairs.emplace_back(t.j, b);
          pairs.emplace_back(t.k, c);
          for (int l = 0; l < m; ++l) {
            if (l == t.i || l == t.j || l == t.k) continue;
            const Eigen::Vector2d pred = xa + A * (frontal_[static_cast<std::size_t>(l)] - mi);
            int best = -1;
            double best_d2 = tol * tol;
            for (int q = 0; q < nb; ++q) {
              if (q == a || q == b || q == c) continue;
              const double d2 = (pixels[static_cast<std::size_t>(q)] - pred).squaredNorm();
              if (d2 < best_d2) {
                best_d2 = d2;
                best = q;
              }
            }
            if (best >= 0) {
              ++votes;
              if (best_d2 < tight * tight) ++tight_votes;
              residual += std::sqrt(best_d2) / tol;
              pairs.emplace_back(l, best);
            }
          }
          if (votes == 0) continue;
          Candidate cand;
          cand.votes = votes;
          cand.tight_votes = tight_votes;
          cand.residual = residual / votes;
          cand.pairs = pairs;
          std::sort(cand.pairs.begin(), cand.pairs.end());
          candidates_.push_back(std::move(cand));
        }
      }
  result.hypotheses = static_cast<int>(candidates_.size());
  // Tight votes first: in clutter, loose votes come by chance; near the camera, where perspective
  // bends the affine prediction most, the loose ones still rank the right hypothesis.
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& x, const Candidate& y) {
    if (x.tight_votes != y.tight_votes) return x.tight_votes > y.tight_votes;
    if (x.votes != y.votes) return x.votes > y.votes;
    if (x.residual != y.residual) return x.residual < y.residual;
    return x.pairs < y.pairs;
  });

  std::vector<Verified> accepted;
  std::vector<std::vector<std::pair<int, int>>> tried;
  auto explained = [&](const Candidate& c) {
    for (const Verified& v : accepted) {
      bool all = true;
      for (const auto& [led, blob] : c.pairs) all = all && v.blob_of_led[static_cast<std::size_t>(led)] == blob;
      if (all) return true;
    }
    return false;
  };
  for (const Candidate& c : candidates_) {
    if (result.verified >= options_.max_candidates) break;
    if (explained(c)) continue;  // a pose already verified contains it
    if (std::find(tried.begin(), tried.end(), c.pairs) != tried.end()) continue;
    tried.push_back(c.pairs);
    ++result.verified;
    Verified v;
    if (!verify(c, pixels, K, width, height, v)) continue;
    if (v.count < options_.min_markers || v.rms > options_.max_reprojection_error_px ||
        v.missing > options_.max_missing_markers)
      continue;
    const bool complete = v.missing == 0 && v.count >= 5 && (v.count == m || v.count == nb);
    accepted.push_back(std::move(v));
    // Every LED or every blob explained, none missing: no other pose can explain as much.
    if (complete) break;
  }
  if (accepted.empty()) return result;
  std::sort(accepted.begin(), accepted.end(), [](const Verified& x, const Verified& y) {
    if (x.count != y.count) return x.count > y.count;
    return x.rms < y.rms;
  });
  const Verified& best = accepted.front();
  for (std::size_t i = 1; i < accepted.size(); ++i) {
    const Verified& other = accepted[i];
    if (other.count < best.count) break;
    const double angle = geometry::so3_angle(other.pose.R.transpose() * best.pose.R);
    const double distance = (other.pose.p - best.pose.p).norm();
    if (angle > options_.distinct_angle_rad || distance > options_.distinct_distance_fraction * best.pose.p.norm()) {
      result.ambiguous = true;
      return result;
    }
  }

  // Covariance from the reprojection Jacobian with respect to (omega, nu), camera axes.
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (std::size_t i = 0; i < best.blob_of_led.size(); ++i) {
    if (best.blob_of_led[i] < 0) continue;
    const Eigen::Vector3d x = best.pose.R * markers_.leds[i].position;
    const Eigen::Vector3d p = x + best.pose.p;
    Eigen::Matrix<double, 2, 3> dproj;
    dproj << K(0, 0) / p.z(), K(0, 1) / p.z(), -(K(0, 0) * p.x() + K(0, 1) * p.y()) / (p.z() * p.z()),  //
        0.0, K(1, 1) / p.z(), -K(1, 1) * p.y() / (p.z() * p.z());
    Eigen::Matrix<double, 3, 6> dp;
    dp.leftCols<3>() = -geometry::hat(x);
    dp.rightCols<3>().setIdentity();
    const Eigen::Matrix<double, 2, 6> J = dproj * dp;
    H += J.transpose() * J;
  }
  const int dof = 2 * best.count - 6;
  const double floor2 = options_.pixel_noise_px * options_.pixel_noise_px;
  const double sigma2 = dof > 0 ? std::max(floor2, best.sse / dof) : floor2;
  result.found = true;
  result.pose = best.pose;
  result.covariance = sigma2 * H.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  result.covariance = 0.5 * (result.covariance + result.covariance.transpose()).eval();
  result.rms_px = best.rms;
  result.markers_used = best.count;
  result.blob_of_led = best.blob_of_led;
  return result;
}

}  // namespace osprey::led_markers
