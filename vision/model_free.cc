#include "vision/model_free.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "scenes/errors.h"

namespace sgcal {
namespace {

struct Line2 {
  Vec2 n;          // unit normal, n.p + c = 0
  double c = 0.0;
  Vec2 dir;        // unit direction
  double t0 = 0.0, t1 = 0.0;  // extent along dir (t = dir.p)
  double length() const { return t1 - t0; }
};

Line2 FromSegment(const cv::Vec4i& s) {
  const Vec2 a(s[0], s[1]), b(s[2], s[3]);
  Line2 l;
  l.dir = (b - a).normalized();
  if (l.dir.y() > 0 || (l.dir.y() == 0 && l.dir.x() < 0)) l.dir = -l.dir;  // a canonical direction
  l.n = Vec2(-l.dir.y(), l.dir.x());
  l.c = -l.n.dot(a);
  l.t0 = std::min(l.dir.dot(a), l.dir.dot(b));
  l.t1 = std::max(l.dir.dot(a), l.dir.dot(b));
  return l;
}

}  // namespace

std::string ModelFreeOptions::Validate() const {
  if (!(min_length_px > 0 && merge_angle_deg > 0 && merge_offset_px > 0 && pair_angle_deg > 0))
    return "model-free: lengths and angles must be > 0";
  if (!(min_gap_px > 0 && max_gap_px > min_gap_px)) return fmt::format("model-free: expected 0 < min gap < max gap, got {} and {}", min_gap_px, max_gap_px);
  if (!(min_overlap > 0 && min_overlap <= 1)) return fmt::format("model-free: min overlap: expected (0, 1], got {}", min_overlap);
  if (max_candidates < 1) return "model-free: max candidates: expected >= 1";
  return "";
}

std::vector<PredictedLeg> FindParallelLinePairs(const cv::Mat& grey, const PinholeIntrinsics& k, const ModelFreeOptions& o) {
  if (const std::string e = o.Validate(); !e.empty()) throw InputError(e);
  cv::Mat g8, edges;
  grey.convertTo(g8, CV_8U);
  cv::GaussianBlur(g8, g8, cv::Size(5, 5), 1.0);
  cv::Canny(g8, edges, 10, 30, 3, true);
  std::vector<cv::Vec4i> segments;
  cv::HoughLinesP(edges, segments, 1.0, CV_PI / 720.0, 40, o.min_length_px / 3.0, 4.0);
  // Merge segments into lines.
  std::vector<Line2> lines;
  const double cos_merge = std::cos(o.merge_angle_deg * CV_PI / 180.0);
  std::sort(segments.begin(), segments.end(), [](const cv::Vec4i& a, const cv::Vec4i& b) {
    return std::hypot(a[2] - a[0], a[3] - a[1]) > std::hypot(b[2] - b[0], b[3] - b[1]);
  });
  for (const cv::Vec4i& s : segments) {
    const Line2 l = FromSegment(s);
    bool merged = false;
    for (Line2& m : lines) {
      const Vec2 mid = 0.5 * (Vec2(s[0], s[1]) + Vec2(s[2], s[3]));
      if (std::abs(m.dir.dot(l.dir)) >= cos_merge && std::abs(m.n.dot(mid) + m.c) <= o.merge_offset_px) {
        m.t0 = std::min(m.t0, l.t0);
        m.t1 = std::max(m.t1, l.t1);
        merged = true;
        break;
      }
    }
    if (!merged) lines.push_back(l);
  }
  lines.erase(std::remove_if(lines.begin(), lines.end(), [&](const Line2& l) { return l.length() < o.min_length_px; }),
              lines.end());
  // Pairs, best (longest common part) first; each line in one pair at most.
  struct Pair {
    size_t a, b;
    double t0, t1;
  };
  std::vector<Pair> pairs;
  const double cos_pair = std::cos(o.pair_angle_deg * CV_PI / 180.0);
  for (size_t a = 0; a < lines.size(); ++a)
    for (size_t b = a + 1; b < lines.size(); ++b) {
      const Line2 &la = lines[a], &lb = lines[b];
      if (la.dir.dot(lb.dir) < cos_pair) continue;
      const double t0 = std::max(la.t0, lb.t0), t1 = std::min(la.t1, lb.t1);
      if (t1 - t0 < o.min_overlap * std::min(la.length(), lb.length())) continue;
      const Vec2 mid_b = lb.dir * (0.5 * (t0 + t1)) - lb.n * lb.c;
      const double gap = std::abs(la.n.dot(mid_b) + la.c);
      if (gap < o.min_gap_px || gap > o.max_gap_px) continue;
      pairs.push_back({a, b, t0, t1});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.t1 - x.t0 > y.t1 - y.t0; });
  std::vector<bool> used(lines.size(), false);
  std::vector<PredictedLeg> out;
  const Eigen::Matrix3d Kt = k.K().transpose(), Kinv = k.K().inverse();
  for (const Pair& p : pairs) {
    if (used[p.a] || used[p.b] || static_cast<int>(out.size()) >= o.max_candidates) continue;
    used[p.a] = used[p.b] = true;
    const Line2 &la = lines[p.a], &lb = lines[p.b];
    auto point = [](const Line2& l, double t) { return Vec2(l.dir * t - l.n * l.c); };
    const double tm = 0.5 * (p.t0 + p.t1);
    const Vec2 inside = 0.5 * (point(la, tm) + point(lb, tm));
    const Vec3 r = Kinv * Vec3(inside.x(), inside.y(), 1.0);
    Vec3 ha = (Kt * Vec3(la.n.x(), la.n.y(), la.c)).normalized();
    Vec3 hb = (Kt * Vec3(lb.n.x(), lb.n.y(), lb.c)).normalized();
    // Interior between the planes: h1.r > 0 > h2.r.
    if (ha.dot(r) < 0) ha = -ha;
    if (hb.dot(r) > 0) hb = -hb;
    // u = h1 x h2 must point up the image: compare with the image direction of the pair.
    const Vec3 u = ha.cross(hb);
    const Vec3 M = Vec3(r.normalized());
    const Vec3 up_px = k.K() * (M + 1e-3 * u), base_px = k.K() * M;
    const bool up = up_px.y() / up_px.z() < base_px.y() / base_px.z();
    Vec3 h1 = ha, h2 = hb;
    if (!up) {  // the other ordering: (h1, h2) = (-hb, -ha) keeps the interior signs and flips u
      h1 = -hb;
      h2 = -ha;
    }
    PredictedLeg leg;
    leg.index = static_cast<int>(out.size()) + 1;
    const Vec3 hs[2] = {h1, h2};
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector3d l = Kinv.transpose() * hs[i];
      l /= std::hypot(l.x(), l.y());
      leg.lines_px[static_cast<size_t>(i)] = l;
      // Segment: the common extent projected onto this line.
      const Vec2 n(l.x(), l.y()), d(-n.y(), n.x());
      const Vec2 p0 = -l.z() * n;
      const Vec2 e0 = point(la, p.t0), e1 = point(la, p.t1);
      leg.segments_px[static_cast<size_t>(i)] = {p0 + d * d.dot(e0 - p0), p0 + d * d.dot(e1 - p0)};
    }
    out.push_back(leg);
  }
  return out;
}

}  // namespace sgcal
