#include "sqgrasp/bench/pcl_lccp.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <algorithm>
#include <map>
#include <numeric>

namespace sqgrasp::bench {

std::vector<std::uint32_t> LccpLabels(const CloudView& cloud, const Segmentation& base,
                                      const LccpOptions& options, int min_object_points) {
  std::vector<std::uint32_t> labels = base.labels;
  using Point = pcl::PointXYZRGBA;
  pcl::PointCloud<Point>::Ptr above(new pcl::PointCloud<Point>);
  std::vector<int> source;  // index into cloud.points of each point of `above`
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < kFirstObjectLabel) continue;
    Point p;
    p.x = static_cast<float>(cloud.points[i].x());
    p.y = static_cast<float>(cloud.points[i].y());
    p.z = static_cast<float>(cloud.points[i].z());
    p.rgba = 0xff808080u;
    above->push_back(p);
    source.push_back(static_cast<int>(i));
    labels[i] = kBackgroundLabel;
  }
  if (above->empty()) return labels;

  pcl::SupervoxelClustering<Point> supervoxels(static_cast<float>(options.voxel_resolution_m),
                                               static_cast<float>(options.seed_resolution_m));
  // No depth-dependent voxel transform: our voxels are metric too.
  supervoxels.setUseSingleCameraTransform(false);
  supervoxels.setInputCloud(above);
  supervoxels.setColorImportance(0.0f);
  supervoxels.setSpatialImportance(static_cast<float>(options.spatial_importance));
  supervoxels.setNormalImportance(static_cast<float>(options.normal_importance));
  std::map<std::uint32_t, pcl::Supervoxel<Point>::Ptr> clusters;
  supervoxels.extract(clusters);
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  supervoxels.getSupervoxelAdjacency(adjacency);

  pcl::LCCPSegmentation<Point> lccp;
  lccp.setConcavityToleranceThreshold(static_cast<float>(options.concavity_tolerance_deg));
  lccp.setSanityCheck(false);
  lccp.setSmoothnessCheck(true, static_cast<float>(options.voxel_resolution_m),
                          static_cast<float>(options.seed_resolution_m),
                          static_cast<float>(options.smoothness_threshold));
  lccp.setKFactor(0);
  lccp.setMinSegmentSize(static_cast<std::uint32_t>(options.min_segment_supervoxels));
  lccp.setInputSupervoxels(clusters, adjacency);
  lccp.segment();
  pcl::PointCloud<pcl::PointXYZL>::Ptr labelled = supervoxels.getLabeledCloud();
  lccp.relabelCloud(*labelled);

  // The labelled cloud is `above` in its order; PCL's label 0: no supervoxel.
  std::map<std::uint32_t, std::vector<int>> members;
  for (size_t k = 0; k < labelled->size() && k < source.size(); ++k) {
    const std::uint32_t segment = (*labelled)[k].label;
    if (segment != 0) members[segment].push_back(source[k]);
  }
  std::vector<const std::vector<int>*> segments;
  for (const auto& [segment, points] : members) {
    if (static_cast<int>(points.size()) >= min_object_points) segments.push_back(&points);
  }
  std::stable_sort(segments.begin(), segments.end(),
                   [](const auto* a, const auto* b) { return a->size() > b->size(); });
  for (size_t k = 0; k < segments.size(); ++k) {
    for (const int i : *segments[k]) labels[i] = kFirstObjectLabel + static_cast<std::uint32_t>(k);
  }
  return labels;
}

}  // namespace sqgrasp::bench
