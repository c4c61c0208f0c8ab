// EuRoC MAV datasets in the ASL layout (Burri et al., "The EuRoC micro aerial vehicle datasets",
// IJRR 2016): mav0/<camera>/data.csv ("#timestamp [ns],filename") with the images in
// mav0/<camera>/data/, and mav0/state_groundtruth_estimate0/data.csv (timestamp [ns], position
// x y z [m], quaternion w x y z, then velocities and biases, ignored): the body (IMU) frame's
// pose, whose x axis points up on the MAV; mav0/<camera>/sensor.yaml's T_BS (body from camera)
// gives the camera's attitude.
#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Geometry>

#include "latentslam/import/timed_tracks.h"

namespace lslam {

// `root` is the sequence folder (holding mav0/) or mav0 itself. Times are seconds since the
// first image's nanosecond timestamp; the ground truth keeps its own times (the importer
// resamples it to the frames). The datasets have no odometry: the ground truth stands in for it.
// The ground truth's attitude is the camera's (CameraAttitudeOf of body * T_BS), its position the
// body's. Throws DataError naming the file, the line and the problem (a missing file, a malformed
// row, timestamps that do not increase, a T_BS that is not a rigid transform).
DatasetRecording ReadEurocDataset(const std::filesystem::path& root, const std::string& camera = "cam0");

// The rotation of T_BS (body from sensor) in a sensor.yaml; DataError when it is missing or not
// a rigid transform.
Eigen::Quaterniond ReadEurocCameraRotation(const std::filesystem::path& sensor_yaml);

}  // namespace lslam
