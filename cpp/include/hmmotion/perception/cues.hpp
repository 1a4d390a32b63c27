// The image cues of seed 002 sec. 4.3.1, computed from the two colour images only: the gradient image (Sobel
// magnitude of the grey image, thresholded and smoothed, values in [0, 1]) whose intensities g_m enter
// seed 002 eq. 4.1, and the triangulated 3-D positions c_i of the hands and the head from skin-colour blobs in both
// images (c_i = 0 when not found). Images are row-major H x W x 3 uint8 RGB (row 0 at the top), the size given by
// the calibration. The segmentation rule, the blob matching and the labels are in docs/notes/perception.md.
#pragma once

#include <cstdint>
#include <vector>

#include "hmmotion/perception/body_model.hpp"
#include "hmmotion/perception/camera.hpp"

namespace hmmotion::perception {

/// Options of the cue extraction.
struct CueSettings {
  double gradient_threshold = 0.25;  ///< Sobel magnitude (grey in [0, 1]) above which a pixel is an edge, > 0
  int smooth_radius = 2;             ///< radius (pixels) of the box filter applied twice to the edge map, >= 0
  int min_blob_pixels = 6;           ///< smaller skin blobs are ignored, >= 1
  double max_row_difference = 8.0;   ///< epipolar tolerance |v_left - v_right| (pixels) of a blob match, > 0
  double max_ray_gap = 0.05;         ///< a match whose rays pass further apart (m) is rejected, > 0
  double head_gate = 0.2;  ///< a triangulated blob within this distance (m) of the model's head is the head, > 0
  /// a pair not near the head must triangulate within upper_arm + forearm + hand_radius + reach_margin (m) of a
  /// shoulder, >= 0
  double reach_margin = 0.15;
  /// Throws InvalidArgument naming the field.
  void validate() const;
};

/// A skin-colour blob in one image.
struct Blob {
  double u = 0.0, v = 0.0;  ///< centroid (continuous pixel coordinates)
  Index pixels = 0;         ///< area
};

/// The cue values one stereo pair gave (seed 002 eq. 4.1's c_i).
struct StereoCues {
  /// c_i (3 x 3, one row each): left hand, right hand, head (world, m); a zero row when not found.
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  bool found[3] = {false, false, false};
  int blobs_left = 0, blobs_right = 0;  ///< skin blobs (>= min_blob_pixels) in each image
};

/// Scratch of the cue extraction, sized from the image at its first use; one per thread.
struct CueWorkspace {
  std::vector<float> grey, gx, tmp;
  std::vector<int> label, stack;
  std::vector<Blob> blobs[2];
};

/// The smoothed gradient image of `rgb` (height x width x 3) into `out` (height x width, values in [0, 1]).
/// Allocation-free once ws has grown to the image size.
void gradient_image(const std::uint8_t* rgb, int width, int height, const CueSettings& settings, CueWorkspace& ws,
                    float* out);

/// Whether an RGB colour is skin (the explicit RGB rule of docs/notes/perception.md).
bool is_skin(std::uint8_t r, std::uint8_t g, std::uint8_t b);

/// The skin blobs of `rgb` (height x width x 3), largest first, at most 8, into `blobs`.
void skin_blobs(const std::uint8_t* rgb, int width, int height, const CueSettings& settings, CueWorkspace& ws,
                std::vector<Blob>& blobs);

/// c_i from the two images: skin blobs in both; candidate pairs on the same epipolar rows whose triangulated point is
/// in front of both cameras and plausible (within head_gate of model.head or within reach of a shoulder); the
/// assignment with the most pairs and then the least total cost Σ (|Δv| / max_row_difference + gap / max_ray_gap),
/// each blob in one pair at most; the head the pair within head_gate of model.head, the hands the two largest
/// remaining pairs labelled by the side of the body (3-D, along the shoulder axis) they are on. Images as above, sizes
/// those of `calib`. Allocation-free once ws has grown to the image size.
void stereo_cues(const std::uint8_t* left_rgb, const std::uint8_t* right_rgb, const StereoCalibration& calib,
                 const UpperBodyModel& model, const CueSettings& settings, CueWorkspace& ws, StereoCues& out);

}  // namespace hmmotion::perception
