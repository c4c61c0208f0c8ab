// map.html: the map as one self-contained interactive page (no network, no server; the page's
// script and the run's data inlined): the experience graph with its loop closures over the
// tracks (ground truth, odometry), pan and zoom, a frame slider that moves the platform, and a
// click on an experience that shows the camera thumbnail of its view cell. The page itself is
// io/map_viewer.html, compiled in.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace lslam {

struct ViewerTrack {
  std::string name;                     // as the layer's check box says it
  std::string color;                    // CSS colour
  bool visible = true;                  // shown when the page opens
  std::vector<Eigen::Vector2d> points;  // one per frame, or any polyline
  std::vector<size_t> breaks;           // a point that starts a new line (no segment into it)
};

// A frame picked out on the platform's track (e.g. a closure lslam-eval judged).
struct ViewerMark {
  size_t frame = 0;
  std::string color;  // CSS colour
  std::string label;  // said when the slider is at that frame
};

struct MapViewerData {
  std::string title, note;
  std::vector<Eigen::Vector2d> experiences;  // in the page's frame (e.g. aligned to ground truth)
  std::vector<int> experience_view_cell;
  std::vector<std::pair<int, int>> links;
  std::vector<bool> link_is_closure;
  std::vector<ViewerTrack> tracks;
  std::vector<Eigen::Vector2d> platform;               // per frame: where the map puts the platform
  std::vector<int> frame_experience, frame_view_cell;  // per frame, or empty (not known)
  std::vector<size_t> closure_frames;
  std::map<int, std::string> thumbnails;  // view cell -> JPEG bytes
  std::vector<ViewerMark> marks;
};

// A small JPEG of an RGB frame for the viewer: at most `width` pixels wide.
std::string ViewerThumbnail(const cv::Mat& rgb, int width = 64);

// The page for `data` (coordinates rounded to the millimetre).
std::string MapViewerPage(const MapViewerData& data);

}  // namespace lslam
