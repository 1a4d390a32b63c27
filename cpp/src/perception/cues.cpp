// Image cues from the two colour images (perception/cues.hpp): gradient image, skin blobs, triangulated c_i.
#include "hmmotion/perception/cues.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"

namespace hmmotion::perception {

void CueSettings::validate() const {
  HMMOTION_CHECK_ARG(std::isfinite(gradient_threshold) && gradient_threshold > 0, "cues.gradient_threshold",
                     "expected > 0, got ", gradient_threshold);
  HMMOTION_CHECK_ARG(smooth_radius >= 0 && smooth_radius <= 32, "cues.smooth_radius", "expected 0..32, got ",
                     smooth_radius);
  HMMOTION_CHECK_ARG(min_blob_pixels >= 1, "cues.min_blob_pixels", "expected >= 1, got ", min_blob_pixels);
  HMMOTION_CHECK_ARG(std::isfinite(max_row_difference) && max_row_difference > 0, "cues.max_row_difference",
                     "expected > 0, got ", max_row_difference);
  HMMOTION_CHECK_ARG(std::isfinite(max_ray_gap) && max_ray_gap > 0, "cues.max_ray_gap", "expected > 0, got ",
                     max_ray_gap);
  HMMOTION_CHECK_ARG(std::isfinite(head_gate) && head_gate > 0, "cues.head_gate", "expected > 0, got ", head_gate);
  HMMOTION_CHECK_ARG(std::isfinite(reach_margin) && reach_margin >= 0, "cues.reach_margin", "expected >= 0, got ",
                     reach_margin);
}

namespace {
void grow(CueWorkspace& ws, int n) {
  const size_t N = static_cast<size_t>(n);
  if (ws.grey.size() < N) {
    ws.grey.assign(N, 0.0f);
    ws.gx.assign(N, 0.0f);
    ws.tmp.assign(N, 0.0f);
    ws.label.assign(N, 0);
    ws.stack.assign(N, 0);
  }
  for (auto& b : ws.blobs) b.reserve(64);
}

// box filter of radius r along rows (dx = 1) or columns (dx = W) from `in` to `out`, zero outside the image
void box(const float* in, float* out, int W, int H, int r, bool rows) {
  const float s = 1.0f / static_cast<float>(2 * r + 1);
  const int n = rows ? W : H, lines = rows ? H : W, step = rows ? 1 : W, jump = rows ? W : 1;
  for (int l = 0; l < lines; ++l) {
    const float* a = in + static_cast<size_t>(l) * jump;
    float* o = out + static_cast<size_t>(l) * jump;
    float acc = 0.0f;
    for (int i = 0; i < std::min(r, n); ++i) acc += a[static_cast<size_t>(i) * step];
    for (int i = 0; i < n; ++i) {
      if (i + r < n) acc += a[static_cast<size_t>(i + r) * step];
      if (i - r - 1 >= 0) acc -= a[static_cast<size_t>(i - r - 1) * step];
      o[static_cast<size_t>(i) * step] = acc * s;
    }
  }
}
}  // namespace

void gradient_image(const std::uint8_t* rgb, int W, int H, const CueSettings& settings, CueWorkspace& ws, float* out) {
  grow(ws, W * H);
  float* g = ws.grey.data();
  for (int i = 0; i < W * H; ++i)
    g[i] = (0.299f * rgb[3 * i] + 0.587f * rgb[3 * i + 1] + 0.114f * rgb[3 * i + 2]) * (1.0f / 255.0f);
  // Sobel magnitude (kernels scaled by 1/4, so a grey step of height h gives h), thresholded to an edge map
  float* e = ws.gx.data();
  const float thr = static_cast<float>(settings.gradient_threshold);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float m = 0.0f;
      if (x > 0 && y > 0 && x < W - 1 && y < H - 1) {
        const float* p = g + static_cast<size_t>(y) * W + x;
        const float a = p[-W - 1], b = p[-W], c = p[-W + 1], d = p[-1], f = p[1], h = p[W - 1], i = p[W], j = p[W + 1];
        const float sx = (c + 2 * f + j) - (a + 2 * d + h), sy = (h + 2 * i + j) - (a + 2 * b + c);
        m = 0.25f * std::sqrt(sx * sx + sy * sy);
      }
      e[static_cast<size_t>(y) * W + x] = m > thr ? 1.0f : 0.0f;
    }
  // smoothed: a box filter of radius r twice in each direction (close to a Gaussian of σ^2 = 2 r (r+1) / 3), then
  // scaled so its maximum is 1
  const int r = settings.smooth_radius;
  if (r == 0) {
    std::copy(e, e + static_cast<size_t>(W) * H, out);
  } else {
    float* t = ws.tmp.data();
    box(e, t, W, H, r, true);
    box(t, out, W, H, r, false);
    box(out, t, W, H, r, true);
    box(t, out, W, H, r, false);
  }
  float mx = 0.0f;
  for (int i = 0; i < W * H; ++i) mx = std::max(mx, out[i]);
  const float inv = mx > 0.0f ? 1.0f / mx : 0.0f;
  for (int i = 0; i < W * H; ++i) out[i] = std::max(0.0f, out[i] * inv);  // the running sums' rounding can dip below 0
}

bool is_skin(std::uint8_t R, std::uint8_t G, std::uint8_t B) {
  // chromaticity (r, g) = (R, G) / (R + G + B) in the skin locus, bright enough, R > G > B
  const int s = R + G + B;
  if (s < 60 || !(R > G && G > B)) return false;
  const double r = static_cast<double>(R) / s, g = static_cast<double>(G) / s;
  return r > 0.38 && r < 0.6 && g > 0.26 && g < 0.37;
}

void skin_blobs(const std::uint8_t* rgb, int W, int H, const CueSettings& settings, CueWorkspace& ws,
                std::vector<Blob>& blobs) {
  grow(ws, W * H);
  blobs.clear();
  int* lab = ws.label.data();
  for (int i = 0; i < W * H; ++i) lab[i] = is_skin(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]) ? -1 : 0;
  int* st = ws.stack.data();
  int next = 1;
  // 4-connected flood fill from every unlabelled skin pixel
  for (int s0 = 0; s0 < W * H; ++s0) {
    if (lab[s0] != -1) continue;
    int top = 0;
    st[top++] = s0;
    lab[s0] = next;
    double su = 0.0, sv = 0.0;
    Index n = 0;
    while (top > 0) {
      const int p = st[--top];
      const int x = p % W, y = p / W;
      su += x + 0.5;
      sv += y + 0.5;
      ++n;
      const int nb[4] = {x > 0 ? p - 1 : -1, x < W - 1 ? p + 1 : -1, y > 0 ? p - W : -1, y < H - 1 ? p + W : -1};
      for (int q : nb)
        if (q >= 0 && lab[q] == -1) {
          lab[q] = next;
          st[top++] = q;
        }
    }
    ++next;
    if (n < settings.min_blob_pixels) continue;
    Blob b;
    b.u = su / n;
    b.v = sv / n;
    b.pixels = n;
    // keep the 8 largest, largest first (insertion into a short sorted list: no allocation past capacity 64)
    if (blobs.size() < 8) {
      blobs.push_back(b);
    } else if (b.pixels > blobs.back().pixels) {
      blobs.back() = b;
    } else {
      continue;
    }
    for (size_t i = blobs.size() - 1; i > 0 && blobs[i].pixels > blobs[i - 1].pixels; --i)
      std::swap(blobs[i], blobs[i - 1]);
  }
}

void stereo_cues(const std::uint8_t* left_rgb, const std::uint8_t* right_rgb, const StereoCalibration& calib,
                 const UpperBodyModel& model, const CueSettings& settings, CueWorkspace& ws, StereoCues& out) {
  const int W = calib.left.width, H = calib.left.height;
  skin_blobs(left_rgb, W, H, settings, ws, ws.blobs[0]);
  skin_blobs(right_rgb, W, H, settings, ws, ws.blobs[1]);
  const std::vector<Blob>&L = ws.blobs[0], &R = ws.blobs[1];
  out = StereoCues();
  out.blobs_left = static_cast<int>(L.size());
  out.blobs_right = static_cast<int>(R.size());
  // candidate pairs: on the same rows (|dv| < max_row_difference), areas within a factor 3, rays meeting within
  // max_ray_gap, in front of both cameras, and plausible: within head_gate of the head or within the arm's reach
  // (plus reach_margin) of a shoulder. A crossed pair of two hands on the same rows triangulates far off the body.
  const int nl = static_cast<int>(L.size()), nr = static_cast<int>(R.size());
  const double reach = model.upper_arm_length + model.forearm_length + model.hand_radius + settings.reach_margin;
  bool ok[8][8];
  double cost[8][8];
  Vector3 cand[8][8];
  for (int i = 0; i < nl; ++i)
    for (int j = 0; j < nr; ++j) {
      ok[i][j] = false;
      const Blob &a = L[static_cast<size_t>(i)], &b = R[static_cast<size_t>(j)];
      const double dv = std::abs(a.v - b.v);
      const double ratio = static_cast<double>(a.pixels) / static_cast<double>(b.pixels);
      if (dv >= settings.max_row_difference || ratio > 3.0 || ratio < 1.0 / 3.0) continue;
      double gap = 0.0;
      const Vector3 p = triangulate(calib, a.u, a.v, b.u, b.v, &gap);
      double u, v;
      if (!(gap < settings.max_ray_gap) || !calib.left.project(p, u, v) || !calib.right.project(p, u, v)) continue;
      const bool near_head = (p - model.head).norm() < settings.head_gate;
      const bool in_reach = std::min((p - model.shoulder_left).norm(), (p - model.shoulder_right).norm()) < reach;
      if (!near_head && !in_reach) continue;
      ok[i][j] = true;
      cand[i][j] = p;
      cost[i][j] = dv / settings.max_row_difference + gap / settings.max_ray_gap;
    }
  // the global assignment: most pairs, then least total cost, a right blob in one pair at most; dynamic programming
  // over (left blob i, set of right blobs used), at most 9 x 256 states, on the stack
  struct Cell {
    int n;
    double cost;
    int pick;  // right blob paired with left blob i, -1 = none
  };
  Cell f[9][256];
  const int masks = 1 << nr;
  for (int m = 0; m < masks; ++m) f[nl][m] = Cell{0, 0.0, -1};
  for (int i = nl - 1; i >= 0; --i)
    for (int m = 0; m < masks; ++m) {
      Cell best = f[i + 1][m];
      best.pick = -1;
      for (int j = 0; j < nr; ++j) {
        if (!ok[i][j] || (m >> j & 1)) continue;
        const Cell& rest = f[i + 1][m | (1 << j)];
        const int n = rest.n + 1;
        const double c = rest.cost + cost[i][j];
        if (n > best.n || (n == best.n && c < best.cost)) best = Cell{n, c, j};
      }
      f[i][m] = best;
    }
  Vector3 pts[8];
  Index area[8];
  int np = 0;
  for (int i = 0, m = 0; i < nl; ++i) {
    const int j = f[i][m].pick;
    if (j < 0) continue;
    m |= 1 << j;
    pts[np] = cand[i][j];
    area[np] = std::min(L[static_cast<size_t>(i)].pixels, R[static_cast<size_t>(j)].pixels);
    ++np;
  }
  // the head: the match nearest the model's head, within head_gate
  int head = -1;
  double hd = settings.head_gate;
  for (int i = 0; i < np; ++i) {
    const double d = (pts[i] - model.head).norm();
    if (d < hd) {
      hd = d;
      head = i;
    }
  }
  if (head >= 0) {
    out.c.row(2) = pts[head].transpose();
    out.found[2] = true;
  }
  // the hands: the two largest other matches, left = further to the body's left
  int h1 = -1, h2 = -1;
  for (int i = 0; i < np; ++i) {
    if (i == head) continue;
    if (h1 < 0 || area[i] > area[h1]) {
      h2 = h1;
      h1 = i;
    } else if (h2 < 0 || area[i] > area[h2]) {
      h2 = i;
    }
  }
  const Vector3 mid = 0.5 * (model.shoulder_left + model.shoulder_right);
  const Vector3 lateral = (model.shoulder_left - model.shoulder_right).normalized();
  auto side = [&](int i) { return (pts[i] - mid).dot(lateral); };
  auto put = [&](int i, int slot) {
    out.c.row(slot) = pts[i].transpose();
    out.found[slot] = true;
  };
  if (h1 >= 0 && h2 >= 0) {
    const bool first_left = side(h1) > side(h2);
    put(first_left ? h1 : h2, 0);
    put(first_left ? h2 : h1, 1);
  } else if (h1 >= 0) {
    put(h1, side(h1) > 0 ? 0 : 1);
  }
}

}  // namespace hmmotion::perception
