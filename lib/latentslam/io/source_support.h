// What the frame sources share: frame buffers reused across Next() calls, the conversion of
// decoded OpenCV images to RGB, frame rates from timestamps, and message texts.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "latentslam/slam/frame_source.h"

namespace lslam {

std::string SizeText(int width, int height);
std::string RectText(const cv::Rect& r);
std::string NumberText(double v);
// 1 / the median interval between timestamps, or `fallback` when there is none.
double MedianRate(const std::vector<double>& t, double fallback);
// std::invalid_argument naming `what` unless hz is positive and finite.
void CheckRate(double hz, const char* what);
// Makes `m` a continuous rows x cols CV_8UC3 matrix, keeping its buffer when it already is one.
void Prepare(cv::Mat& m, int rows, int cols);
// A decoded OpenCV image (BGR, or gray / BGRA) into `rgb`, reusing rgb's buffer.
void ToRgb(const cv::Mat& src, cv::Mat& rgb);
// Resets what a source may not know of the next frame.
void ClearExtras(Frame& f);
// Splits at commas, trimming spaces around each part.
std::vector<std::string> SplitCsv(const std::string& line);
std::string Trim(const std::string& s);

}  // namespace lslam
