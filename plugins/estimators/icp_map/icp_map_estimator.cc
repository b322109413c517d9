// Estimator plugin `icp_map`: the feature-map localisation of Kim & Kim ("Generation of Feature
// Map for Improving Localization of Mobile Robot based on Stereo Camera"): the triangulated
// feature points of frame t are aligned by ICP with the feature map of frames 0..t-1, then merged
// into it. The map lives in the first camera's frame.
//
// Per frame: the current points are moved by the pose guess (previous pose · odometry prior, or
// the previous pose without a prior), the map is cropped to a sphere around the guessed camera
// position (speed; crop_radius_m = 0 uses the whole map) and, for the search, to the current
// points' surroundings (box_margin_m, the same result), PCL's point-to-point ICP aligns them,
// and a valid alignment is merged into the map, which is then voxel-downsampled (voxel_m) and
// capped at max_points (the points farthest from the current camera go first), so the map stays
// bounded however long the sequence.
//
// anchor: where the frame's registration starts and its increment is measured from. estimate
// (default): the estimator's own previous pose in the map, a chain of its increments, which the
// fusion composes as relative motions. fused: the previous frame's fused pose (the host's
// EstimatorInput::cam_first_from_cam_prev_fused), the paper's loop: "the compensated position is
// updated as the position of the current frame". ICP then registers the frame against the map
// from fused pose x odometry, and the increment it reports, composed with the fused pose, is the
// camera's absolute pose in the map's frame: the measurement of the ekf's vision_model: absolute.
//
// ICP is local: it converges from a guess within about max_correspondence_m of the truth. The
// paper's guess is the encoders' prediction, so by default (prior: odometry) the plugin needs
// wheel odometry and a pipeline with it is refused on a sequence without: with the host's
// constant-velocity guess instead (prior: any) the first frames of a car at 1.2 m a frame have no
// usable guess, and on KITTI 06 kim-feature-matching ended 17.6 m off (kim-proposed, with more
// points, 0.30 m).
#include "plugins/estimators/icp_map/point_tree.h"
#include "stereobench/plugin.h"

#include <Eigen/Geometry>
#include <pcl/common/transforms.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace stereobench {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// A PointTree over a cloud's points, read in place (pcl::PointXYZ: x, y, z and a pad float).
void BuildTree(const Cloud& cloud, icp_detail::PointTree* tree) {
  static_assert(sizeof(pcl::PointXYZ) == 4 * sizeof(float), "PointXYZ is x, y, z, pad");
  tree->Build(cloud.empty() ? nullptr : cloud[0].data, cloud.size(), 4);
}

// PCL's point-to-point ICP (pcl::IterativeClosestPoint: nearest-neighbour correspondences within
// the maximum distance, optionally reciprocal, the SVD rigid update, PCL's convergence criteria)
// with its correspondence search built once per alignment instead of once per iteration. PCL's
// reciprocal mode rebuilds a k-d tree of the moved source points in every iteration, and its
// correspondence estimation rebuilds the target tree that align() has just built. Here one tree
// of the target is built per alignment (align()'s own is switched off: the caller passes
// force_no_recompute), and the reciprocal query for a map point runs against one tree of the
// source points where they were given, with the map point moved back by the inverse of the
// current estimate: a rigid motion preserves distances, so the nearest source point is the same
// one. The trees are the plugin's own (icp_detail::PointTree), and each query point keeps the few
// tree points near it while it moves less than a tenth of the correspondence distance
// (icp_detail::MovingNearest): a source point its map points, a map point moved back its source
// points; in most iterations a query scans that short list instead of descending a tree. The
// loop below is IterativeClosestPoint::computeTransformation (PCL 1.13) with those changes; the
// correspondences are the same (equally near points: the lowest index; PCL's FLANN tree breaks
// such ties by its own order, which is why icp_map drops repeated points, see
// DropRepeatedPoints).
class IcpOneTreePerAlignment : public pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  int iterations() const { return nr_iterations_; }
  // After align(): the nearest map point within the correspondence distance of `q`, the final
  // position of source point `i` (its squared distance in *sq), or -1; for the caller's inlier
  // count. The same answer as the target tree's, from the point's candidates (it has hardly moved
  // since the last iteration).
  int FinalNearest(size_t i, const float* q, float* sq) { return nearest_.Nearest(i, q, sq); }
  // The largest distance any source point moved from where it was given (at the guess), over
  // all iterations of the last align().
  float max_displacement() const { return max_displacement_; }

 protected:
  void computeTransformation(Cloud& output, const Matrix4& guess) override {
    nr_iterations_ = 0;
    converged_ = false;
    final_transformation_ = guess;
    Cloud moved;
    pcl::transformPointCloud(*input_, moved, guess);
    const Cloud start = moved;
    max_displacement_ = 0;
    transformation_ = Matrix4::Identity();
    BuildTree(*target_, &target_tree_);
    if (use_reciprocal_correspondence_) BuildTree(*input_, &source_tree_);
    // A source point's map candidates stay valid while it moves less than a tenth of the
    // correspondence distance (5 cm at 0.5 m) from where they were collected.
    const float max_dist = static_cast<float>(corr_dist_threshold_);
    nearest_.Reset(&target_tree_, moved.size(), max_dist, 0.1f * max_dist);
    // Likewise the map points moved back into the source frame, for the reciprocal check.
    if (use_reciprocal_correspondence_) {
      nearest_back_.Reset(&source_tree_, target_->size(), max_dist, 0.1f * max_dist);
    }

    convergence_criteria_->setMaximumIterations(max_iterations_);
    convergence_criteria_->setRelativeMSE(euclidean_fitness_epsilon_);
    convergence_criteria_->setTranslationThreshold(transformation_epsilon_);
    convergence_criteria_->setRotationThreshold(transformation_rotation_epsilon_ > 0
                                                    ? transformation_rotation_epsilon_
                                                    : 1.0 - transformation_epsilon_);
    do {
      previous_transformation_ = transformation_;
      correspondences_->clear();
      const Matrix4 source_from_moved = final_transformation_.inverse();
      for (int i = 0; i < static_cast<int>(moved.size()); ++i) {
        float sq = 0;
        const int t = nearest_.Nearest(i, moved[i].data, &sq);
        if (t < 0) continue;
        if (use_reciprocal_correspondence_) {
          // Reciprocal: no source point nearer to the map point than source point i.
          const Eigen::Vector3f back =
              source_from_moved.topLeftCorner<3, 3>() * (*target_)[t].getVector3fMap() +
              source_from_moved.topRightCorner<3, 1>();
          // Source point i is sqrt(sq) from the map point (up to the rounding of the two
          // frames' floats, far below the 1 cm added): a bound for the search.
          const float hint = std::sqrt(sq) + 0.01f;
          float back_sq = 0;
          if (nearest_back_.Nearest(t, back.data(), &back_sq, hint * hint) != i) continue;
        }
        correspondences_->emplace_back(i, t, sq);
      }
      if (correspondences_->size() < min_number_correspondences_) {
        convergence_criteria_->setConvergenceState(pcl::registration::DefaultConvergenceCriteria<
                                                   float>::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES);
        converged_ = false;
        break;
      }
      transformation_estimation_->estimateRigidTransformation(moved, *target_, *correspondences_,
                                                              transformation_);
      pcl::transformPointCloud(moved, moved, transformation_);
      for (size_t i = 0; i < moved.size(); ++i) {
        max_displacement_ = std::max(
            max_displacement_, (moved[i].getVector3fMap() - start[i].getVector3fMap()).norm());
      }
      final_transformation_ = transformation_ * final_transformation_;
      ++nr_iterations_;
      converged_ = static_cast<bool>(*convergence_criteria_);
    } while (
        convergence_criteria_->getConvergenceState() ==
        pcl::registration::DefaultConvergenceCriteria<float>::CONVERGENCE_CRITERIA_NOT_CONVERGED);
    pcl::transformPointCloud(*input_, output, final_transformation_);
  }

 private:
  icp_detail::PointTree target_tree_, source_tree_;
  icp_detail::MovingNearest nearest_;       // the source points' nearest map points
  icp_detail::MovingNearest nearest_back_;  // the map points' nearest source points
  float max_displacement_ = 0;
};

class IcpMapEstimator : public Estimator {
 public:
  IcpMapEstimator(const ParamValues& p, const HostServices& /*host*/)
      : max_correspondence_m_(p.GetDouble("max_correspondence_m")),
        max_iterations_(static_cast<int>(p.GetInt("max_iterations"))),
        transformation_epsilon_(p.GetDouble("transformation_epsilon")),
        euclidean_fitness_epsilon_(p.GetDouble("euclidean_fitness_epsilon")),
        voxel_m_(p.GetDouble("voxel_m")),
        max_points_(static_cast<size_t>(p.GetInt("max_points"))),
        crop_radius_m_(p.GetDouble("crop_radius_m")),
        box_margin_m_(p.GetDouble("box_margin_m")),
        min_points_(static_cast<int>(p.GetInt("min_points"))),
        min_inliers_(static_cast<int>(p.GetInt("min_inliers"))),
        max_fitness_m2_(p.GetDouble("max_fitness_m2")),
        max_depth_m_(p.GetDouble("max_depth_m")),
        reciprocal_(p.GetBool("reciprocal")),
        max_invalid_frames_(static_cast<int>(p.GetInt("max_invalid_frames"))),
        needs_odometry_(p.GetString("prior") == "odometry"),
        anchor_fused_(p.GetString("anchor") == "fused"),
        map_(new Cloud),
        target_(new Cloud),
        box_target_(new Cloud),
        source_(new Cloud) {}

  uint32_t Needs() const override {
    return needs_odometry_ ? SB_FLAG_NEEDS_ODOMETRY : SB_FLAG_NONE;
  }

  MotionEstimate Estimate(const EstimatorInput& input) override {
    MotionEstimate out;
    if (input.cur == nullptr)
      throw Error(ErrorCode::kInput, "icp_map: EstimatorInput::cur is null");

    // Current points in the current camera frame.
    cur_points_.clear();
    for (const Feature& f : input.cur->features) {
      if (!f.has_point || !f.cam_point.allFinite()) continue;
      if (max_depth_m_ > 0 && f.cam_point.z() > max_depth_m_) continue;
      cur_points_.push_back(f.cam_point);
    }
    DropRepeatedPoints(&cur_points_);
    const int n = static_cast<int>(cur_points_.size());
    out.used = n;

    if (!initialised_) {
      first_from_prev_ = Eigen::Isometry3d::Identity();
      Merge(first_from_prev_);
      initialised_ = map_->size() > 0;
      out.reason = initialised_ ? "first frame: map initialised with " +
                                      std::to_string(map_->size()) + " points"
                                : "first frame: no triangulated points";
      return out;
    }

    // anchor: fused: the previous pose is the fused one (the map stays in the first camera's
    // frame, which is the fused trajectory's origin too).
    if (anchor_fused_ && input.cam_first_from_cam_prev_fused) {
      first_from_prev_ = *input.cam_first_from_cam_prev_fused;
    }
    const Eigen::Isometry3d prior =
        input.cam_prev_from_cam_cur_prior.value_or(Eigen::Isometry3d::Identity());
    const Eigen::Isometry3d first_from_guess = first_from_prev_ * prior;
    if (n < min_points_) {
      first_from_prev_ = first_from_guess;  // dead-reckon on the prior; keep the map clean
      out.reason = "too few triangulated points: " + std::to_string(n) +
                   " < min_points = " + std::to_string(min_points_);
      return out;
    }

    CropMap(first_from_guess.translation());
    if (static_cast<int>(target_->size()) < min_points_) {
      // Nothing of the map around here (a jump, or the map was emptied): re-seed at the guess.
      first_from_prev_ = first_from_guess;
      Merge(first_from_guess);
      out.reason = "map has " + std::to_string(target_->size()) +
                   " points near the current pose; re-seeded at the prior";
      return out;
    }

    // Source: the current points at the guess, relative to the guessed camera position so that
    // PCL's float arithmetic works on small coordinates (the map crop is shifted likewise).
    const Eigen::Vector3d origin = first_from_guess.translation();
    source_->resize(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d q = first_from_guess * cur_points_[i] - origin;
      (*source_)[i] = pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                    static_cast<float>(q.z()));
    }
    for (auto& pt : target_->points) {
      pt.x -= static_cast<float>(origin.x());
      pt.y -= static_cast<float>(origin.y());
      pt.z -= static_cast<float>(origin.z());
    }
    // ICP against the map points near the current points only: those inside the current points'
    // bounding box grown by max_correspondence_m + box_margin_m. While no current point moves more
    // than box_margin_m from the guess, no map point outside that box can come within
    // max_correspondence_m of one, so the correspondences, and the result, are those of the
    // whole crop (up to exact ties between equidistant map points, which a tree of other points
    // may break the other way; half the points on KITTI 06: a smaller tree, faster queries). When a
    // point moved farther, the alignment is run again on the whole crop, with a fresh ICP object
    // (PCL's convergence criteria keep state between alignments).
    std::optional<IcpOneTreePerAlignment> icp;
    Cloud aligned;
    if (box_margin_m_ > 0) {
      CropToBox(*source_, static_cast<float>(max_correspondence_m_ + box_margin_m_));
      Align(box_target_, &icp.emplace(), &aligned);
    }
    if (!icp || icp->max_displacement() > box_margin_m_) Align(target_, &icp.emplace(), &aligned);

    // The correction found in the shifted frame, back in the first camera's frame.
    const Eigen::Matrix4d c = icp->getFinalTransformation().cast<double>();
    Eigen::Isometry3d shifted_correction = Eigen::Isometry3d::Identity();
    shifted_correction.linear() = c.topLeftCorner<3, 3>();
    shifted_correction.translation() = c.topRightCorner<3, 1>();
    // Orthonormalise: the float 4x4 carries rounding.
    shifted_correction.linear() =
        Eigen::Quaterniond(shifted_correction.linear()).normalized().toRotationMatrix();
    const Eigen::Translation3d to_origin(origin);
    const Eigen::Isometry3d first_from_cur =
        to_origin * shifted_correction * to_origin.inverse() * first_from_guess;

    // Inliers: aligned points with a map neighbour within max_correspondence_m.
    int inliers = 0;
    double sum_sq = 0;
    for (size_t i = 0; i < aligned.size(); ++i) {
      float sq = 0;
      if (icp->FinalNearest(i, aligned[i].data, &sq) >= 0) {
        ++inliers;
        sum_sq += sq;
      }
    }
    out.inliers = inliers;
    out.fitness = inliers > 0 ? sum_sq / inliers : std::numeric_limits<double>::infinity();

    const Eigen::Isometry3d first_from_prev = first_from_prev_;
    if (!icp->hasConverged() || inliers < min_inliers_ || out.fitness > max_fitness_m2_) {
      first_from_prev_ = first_from_guess;
      out.reason = std::string(icp->hasConverged() ? "ICP converged" : "ICP did not converge") +
                   " with " + std::to_string(inliers) +
                   " inliers (min_inliers = " + std::to_string(min_inliers_) + "), fitness " +
                   std::to_string(out.fitness) +
                   " m^2 (max_fitness_m2 = " + std::to_string(max_fitness_m2_) + ")";
      // A failed frame is not merged (it would smear the map). When frames keep failing the map
      // no longer describes the scene around the camera: start it again at the guessed pose.
      if (++invalid_streak_ >= max_invalid_frames_) {
        map_->clear();
        Merge(first_from_guess);
        invalid_streak_ = 0;
        out.reason += "; map reset after " + std::to_string(max_invalid_frames_) + " failed frames";
      }
      return out;
    }
    invalid_streak_ = 0;
    out.valid = true;
    out.cam_prev_from_cam_cur = first_from_prev.inverse() * first_from_cur;
    first_from_prev_ = first_from_cur;
    Merge(first_from_cur);
    return out;
  }

  std::vector<Eigen::Vector3d> MapPoints() const override {
    std::vector<Eigen::Vector3d> points;
    points.reserve(map_->size());
    for (const auto& pt : map_->points) points.emplace_back(pt.x, pt.y, pt.z);
    return points;
  }

 private:
  void Align(const Cloud::Ptr& target, IcpOneTreePerAlignment* icp, Cloud* aligned) const {
    icp->setMaxCorrespondenceDistance(max_correspondence_m_);
    icp->setMaximumIterations(max_iterations_);
    icp->setTransformationEpsilon(transformation_epsilon_);
    icp->setEuclideanFitnessEpsilon(euclidean_fitness_epsilon_);
    icp->setUseReciprocalCorrespondences(reciprocal_);
    icp->setInputSource(source_);
    icp->setInputTarget(target);
    // The target tree is built by computeTransformation, not by align().
    icp->setSearchMethodTarget(icp->getSearchMethodTarget(), /*force_no_recompute=*/true);
    icp->align(*aligned);
  }

  // Drops every point within kSamePointM (in each coordinate) of an earlier one: the same point
  // twice. Two features can triangulate to one point: ORB finds a corner at several pyramid levels
  // at one position (842.4 = 1.2 x 702 = 1.44 x 585 px, equal up to rounding) and block matching
  // gives both the same disparity (KITTI 06: 1-3 a frame). Twice, a point would weigh twice in
  // the map's voxel means and, without the reciprocal check, in ICP; with the check the two
  // copies tie for their map point (their float distances to it are equal), and which one wins
  // would depend on the order of the search structure. Distinct corners are a pixel apart or
  // more: over 1 mm at 1 m depth.
  static constexpr double kSamePointM = 1e-4;
  static void DropRepeatedPoints(std::vector<Eigen::Vector3d>* points) {
    const std::vector<Eigen::Vector3d>& p = *points;
    const int n = static_cast<int>(p.size());
    std::vector<int> by_x(n);
    for (int i = 0; i < n; ++i) by_x[i] = i;
    std::sort(by_x.begin(), by_x.end(), [&p](int a, int b) { return p[a].x() < p[b].x(); });
    std::vector<char> repeated(n, 0);
    bool any = false;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d& a = p[by_x[k]];
      for (int m = k + 1; m < n && p[by_x[m]].x() - a.x() <= kSamePointM; ++m) {
        if ((p[by_x[m]] - a).cwiseAbs().maxCoeff() <= kSamePointM) {
          repeated[std::max(by_x[k], by_x[m])] = any = true;
        }
      }
    }
    if (!any) return;
    int w = 0;
    for (int i = 0; i < n; ++i) {
      if (!repeated[i]) (*points)[w++] = p[i];
    }
    points->resize(w);
  }

  // box_target_ = the points of target_ inside the bounding box of `points` grown by `grow`.
  void CropToBox(const Cloud& points, float grow) {
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
    Eigen::Vector3f hi = -lo;
    for (const auto& pt : points.points) {
      lo = lo.cwiseMin(pt.getVector3fMap());
      hi = hi.cwiseMax(pt.getVector3fMap());
    }
    lo.array() -= grow;
    hi.array() += grow;
    box_target_->clear();
    for (const auto& pt : target_->points) {
      const Eigen::Vector3f q = pt.getVector3fMap();
      if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) {
        box_target_->push_back(pt);
      }
    }
  }

  // target_ = the map points within crop_radius_m of `center` (all of them when 0).
  void CropMap(const Eigen::Vector3d& center) {
    target_->clear();
    const double r2 = crop_radius_m_ * crop_radius_m_;
    for (const auto& pt : map_->points) {
      if (crop_radius_m_ > 0) {
        const double dx = pt.x - center.x(), dy = pt.y - center.y(), dz = pt.z - center.z();
        if (dx * dx + dy * dy + dz * dz > r2) continue;
      }
      target_->push_back(pt);
    }
  }

  // Adds the current points at `first_from_cur` to the map, downsamples and caps it.
  void Merge(const Eigen::Isometry3d& first_from_cur) {
    for (const Eigen::Vector3d& p : cur_points_) {
      const Eigen::Vector3d q = first_from_cur * p;
      map_->push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                    static_cast<float>(q.z())));
    }
    if (voxel_m_ > 0 && !map_->empty()) {
      pcl::VoxelGrid<pcl::PointXYZ> grid;
      const float leaf = static_cast<float>(voxel_m_);
      grid.setLeafSize(leaf, leaf, leaf);
      grid.setInputCloud(map_);
      Cloud::Ptr filtered(new Cloud);
      grid.filter(*filtered);
      map_ = filtered;
    }
    if (map_->size() > max_points_) {
      // Keep the max_points nearest to the current camera.
      const Eigen::Vector3f c = first_from_cur.translation().cast<float>();
      auto d2 = [&c](const pcl::PointXYZ& p) { return (p.getVector3fMap() - c).squaredNorm(); };
      std::nth_element(
          map_->points.begin(), map_->points.begin() + max_points_, map_->points.end(),
          [&d2](const pcl::PointXYZ& a, const pcl::PointXYZ& b) { return d2(a) < d2(b); });
      map_->points.resize(max_points_);
      map_->width = static_cast<uint32_t>(max_points_);
      map_->height = 1;
    }
  }

  double max_correspondence_m_;
  int max_iterations_;
  double transformation_epsilon_;
  double euclidean_fitness_epsilon_;
  double voxel_m_;
  size_t max_points_;
  double crop_radius_m_;
  double box_margin_m_;
  int min_points_;
  int min_inliers_;
  double max_fitness_m2_;
  double max_depth_m_;
  bool reciprocal_;
  int max_invalid_frames_;
  bool needs_odometry_;
  bool anchor_fused_;
  int invalid_streak_ = 0;

  bool initialised_ = false;
  Eigen::Isometry3d first_from_prev_ = Eigen::Isometry3d::Identity();  // previous camera pose
  Cloud::Ptr map_;                                                     // first camera frame
  Cloud::Ptr target_;                                                  // per-frame crop of the map
  Cloud::Ptr box_target_;  // the part of target_ near the current points (CropToBox)
  Cloud::Ptr source_;      // per-frame current points at the guess
  std::vector<Eigen::Vector3d> cur_points_;
};

const StereobenchParamSpec kParams[] = {
    EnumParam(
        "prior", "odometry", "odometry,any",
        "the ICP's initial guess: the wheel odometry's prediction (the paper; the pipeline is "
        "refused without it), or any prior the host has (without odometry: constant "
        "velocity)"),
    EnumParam("anchor", "estimate", "estimate,fused",
              "where each registration starts and its increment is measured from: the "
              "estimator's own previous pose (a chain of increments), or the previous fused pose "
              "(the paper: the compensated position becomes the current frame's; with the ekf's "
              "vision_model: absolute)"),
    DoubleParam("max_correspondence_m", 0.5, 0.001, 100.0, "m",
                "ICP pairs farther apart are ignored"),
    IntParam("max_iterations", 50, 1, 10000, "", "ICP iteration cap"),
    DoubleParam("transformation_epsilon", 1e-8, 0.0, 1.0, "",
                "ICP stops when the transform changes less (squared)"),
    DoubleParam("euclidean_fitness_epsilon", 1e-6, 0.0, 1.0, "m^2",
                "ICP stops when the mean squared error changes less"),
    DoubleParam("voxel_m", 0.05, 0.0, 10.0, "m", "map voxel-grid leaf, 0 = no downsampling"),
    IntParam("max_points", 100000, 100, 100000000, "",
             "map size cap; the points farthest from the camera are dropped"),
    DoubleParam("crop_radius_m", 30.0, 0.0, 1e6, "m",
                "ICP target = map points within this distance of the guess, 0 = whole map"),
    DoubleParam("box_margin_m", 1.0, 0.0, 1e6, "m",
                "ICP first against the map points within max_correspondence_m + this of the "
                "current points' bounding box, again on the whole crop if a point moved farther "
                "(the same result, faster); 0 = always the whole crop"),
    IntParam("min_points", 10, 3, 1000000, "", "fewest current 3D points to align"),
    IntParam("min_inliers", 10, 3, 1000000, "", "fewest points with a map neighbour after ICP"),
    DoubleParam("max_fitness_m2", 0.05, 0.0, 1e6, "m^2",
                "largest mean squared inlier distance of a valid estimate"),
    DoubleParam("max_depth_m", 40.0, 0.0, 1e6, "m",
                "current points deeper than this are ignored (noisy), 0 = none"),
    BoolParam("reciprocal", true,
              "pair points only when each is the other's nearest (resists new, unmapped points)"),
    IntParam("max_invalid_frames", 5, 1, 1000000, "",
             "consecutive failed frames after which the map restarts at the guessed pose"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::IcpMapEstimator, "icp_map", "1.0.0",
                            "ICP of the frame's feature points against the accumulated feature "
                            "map (Kim)",
                            stereobench::kParams, SB_FLAG_NONE)
