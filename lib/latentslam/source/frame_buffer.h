// What a frame source does to the frame it hands out: an RGB buffer reused from one Next() to
// the next, decoded OpenCV images converted into it, and the fields it cannot know cleared.
#pragma once

#include <opencv2/core.hpp>

#include "latentslam/slam/frame_source.h"

namespace lslam {

// Makes `m` a continuous rows x cols CV_8UC3 matrix, keeping its buffer when it already is one.
void PrepareRgb(cv::Mat& m, int rows, int cols);
// A decoded OpenCV image (BGR, or gray / BGRA) into `rgb`, reusing rgb's buffer.
void ToRgb(const cv::Mat& src, cv::Mat& rgb);
// Resets what a source may not know of the next frame (odometry, velocity, action, ground truth).
void ClearExtras(Frame& f);

}  // namespace lslam
