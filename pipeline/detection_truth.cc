#include "pipeline/detection_truth.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "io/image_io.h"
#include "io/json_file.h"
#include "scenes/errors.h"
#include "vision/leg_detector.h"
#include "vision/subpixel_edges.h"

namespace sgcal {
namespace {

using nlohmann::json;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct TruthLeg {
  std::string status;
  bool fully_visible = false;
  std::array<Eigen::Vector3d, 2> lines;
  std::array<std::array<Vec2, 2>, 2> segments;
};

}  // namespace

json DetectionTruthSummary::ToJson() const {
  return {{"frames", frames},
          {"observed_legs", observed},
          {"visible", visible},
          {"visible_found", visible_found},
          {"fully_visible", fully_visible},
          {"strong", strong},
          {"strong_found", strong_found},
          {"recall_strong", recall_strong()},
          {"strong_missed", strong_missed},
          {"hidden", hidden},
          {"ok_on_occluded", ok_on_occluded},
          {"ok_on_out_of_view", ok_on_out_of_view},
          {"offset_samples", offset_samples},
          {"offset_rms_px", offset_rms_px},
          {"offset_median_px", offset_median_px},
          {"offset_max_px", offset_max_px},
          {"offset_mean_outward_px", offset_mean_outward_px},
          {"sigma_offset_rms_px", sigma_offset_rms_px},
          {"sigma_offset_median_px", sigma_offset_median_px}};
}

std::string DetectionTruthSummary::BriefReport() const {
  return fmt::format("against the truth: recall {}/{} ({:.2f} %) of fully visible legs with contrast >= 5x noise, "
                     "{}/{} of visible legs; {} reported ok on occluded legs, {} on legs out of view; outline "
                     "offset RMS {:.4f} px (median {:.4f}, max {:.3f}, mean outward {:+.4f}, {} samples); the "
                     "detector's sigma_offset RMS {:.4f} px (median {:.4f})",
                     strong_found, strong, 100.0 * recall_strong(), visible_found, visible, ok_on_occluded,
                     ok_on_out_of_view, offset_rms_px, offset_median_px, offset_max_px, offset_mean_outward_px,
                     offset_samples, sigma_offset_rms_px, sigma_offset_median_px);
}

DetectionTruthFrame EvaluateFrameAgainstTruth(const DatasetManifest& dataset, const DatasetEntry* entry,
                                              const FrameObservation& f, const cv::Mat& grey_read) {
  DetectionTruthFrame s;
  if (entry == nullptr || !entry->frame_is_truth) return s;
  const std::string truth_path = dataset.Path(entry->frame);
  const json t = ReadJsonFile(truth_path, "sgcal-truth");
  JsonReader r{truth_path};
  std::map<int, TruthLeg> truth;
  try {
    for (const json& jl : r.Get(t, "legs", "")) {
      TruthLeg leg;
      leg.status = r.String(r.Get(jl, "status", "legs[]"), "legs[].status");
      if (leg.status == "ok") {
        const json& vf = r.Get(jl, "visible_fraction", "legs[]");
        leg.fully_visible = vf.is_array() && vf.size() == 2 && vf[0].get<double>() >= 1.0 && vf[1].get<double>() >= 1.0;
        for (size_t i = 0; i < 2; ++i) {
          const json& l = jl["lines_px"][i];
          leg.lines[i] = Eigen::Vector3d(l[0].get<double>(), l[1].get<double>(), l[2].get<double>());
          for (size_t e = 0; e < 2; ++e)
            leg.segments[i][e] = Vec2(jl["segments_px"][i][e][0].get<double>(), jl["segments_px"][i][e][1].get<double>());
        }
      }
      truth[r.Integer(r.Get(jl, "index", "legs[]"), "legs[].index")] = leg;
    }
  } catch (const json::exception& e) {
    throw InputError(truth_path, "legs", "the truth of conventions.md", e.what());
  }
  s.counted = true;
  cv::Mat grey;  // the ideal image, loaded when a fully visible leg needs its contrast
  double noise = 0.0;
  for (const LegAxisObservation& o : f.legs) {
    const auto tl = truth.find(o.leg);
    if (tl == truth.end()) continue;
    const TruthLeg& T = tl->second;
    ++s.observed;
    if (T.status != "ok") {
      ++s.hidden;
      if (o.ok()) ++(T.status == "occluded" ? s.ok_on_occluded : s.ok_on_out_of_view);
      continue;
    }
    ++s.visible;
    s.visible_found += o.ok();
    if (o.ok() && o.lines_px.size() == 2) {
      for (size_t i = 0; i < 2; ++i)
        for (double a : {0.25, 0.5, 0.75}) {
          const Vec2 p = T.segments[i][0] + a * (T.segments[i][1] - T.segments[i][0]);
          // The detected line's distance to the true outline's point (orientation-free).
          double best = 1e9;
          const Eigen::Vector3d* nearest = nullptr;
          size_t nearest_index = 0;
          for (size_t li = 0; li < o.lines_px.size(); ++li) {
            const Eigen::Vector3d& l = o.lines_px[li];
            const double d = std::abs(l.x() * p.x() + l.y() * p.y() + l.z());
            if (d < best) best = d, nearest = &l, nearest_index = li;
          }
          if (o.measured) s.sigmas.push_back((*o.measured)[nearest_index].sigma_offset_px);
          // Signed: outward (the leg drawn wider) when p and the other outline lie on the same side of the
          // detected line, inward when the line runs between them.
          const Vec2 q = T.segments[1 - i][0] + a * (T.segments[1 - i][1] - T.segments[1 - i][0]);
          const double side_p = nearest->x() * p.x() + nearest->y() * p.y() + nearest->z();
          const double side_q = nearest->x() * q.x() + nearest->y() * q.y() + nearest->z();
          s.offsets.emplace_back(best, (side_p * side_q > 0.0 ? 1.0 : -1.0) * best);
        }
    }
    if (!T.fully_visible) continue;
    ++s.fully_visible;
    if (grey.empty()) {
      if (!grey_read.empty()) {
        grey = grey_read;  // the same levels as below, read once by the detector
      } else {
        const GrayImage image = ReadGrayImage(dataset.Path(entry->image));
        const float scale = 255.0f / static_cast<float>((1 << std::clamp(image.bits, 8, 16)) - 1);
        grey.create(image.height, image.width, CV_32F);
        for (int v = 0; v < image.height; ++v)
          for (int u = 0; u < image.width; ++u)
            grey.at<float>(v, u) = scale * image.values[static_cast<size_t>(v) * static_cast<size_t>(image.width) + static_cast<size_t>(u)];
      }
      noise = ImageNoiseSigma(grey);
      const FrameInfo info = ReadFrameInfo(truth_path);
      if (info.intrinsics.has_distortion()) grey = UndistortImage(grey, info.intrinsics);
    }
    if (OutlineContrast(grey, PredictedLeg{o.leg, T.lines, T.segments, {}}) < 5.0 * noise) continue;
    ++s.strong;
    if (o.ok()) ++s.strong_found;
    else s.strong_missed.push_back(std::string(ToString(o.status)) + (o.reason.empty() ? "" : " (" + o.reason + ")"));
  }
  return s;
}

DetectionTruthSummary EvaluateDetectionAgainstTruth(const DatasetManifest& dataset, const ObservationSet& set, int threads) {
  SGCAL_CHECK(threads >= 1, "threads must be >= 1");
  std::map<std::string, const DatasetEntry*> entries;
  for (const DatasetEntry& e : dataset.frames) entries[e.id] = &e;
  // The frames (their truth files and images) are read and evaluated by `threads` workers, each taking
  // the next frame; the first error (in frame order) is rethrown.
  const size_t n = set.frames.size();
  std::vector<DetectionTruthFrame> parts(n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < n;) {
      const auto it = entries.find(set.frames[i].id);
      try {
        parts[i] = EvaluateFrameAgainstTruth(dataset, it == entries.end() ? nullptr : it->second, set.frames[i]);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> workers;
  for (int k = 1; k < std::min<int>(threads, static_cast<int>(n)); ++k) workers.emplace_back(work);
  work();
  for (std::thread& w : workers) w.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return SumDetectionTruth(parts);
}

// Summed in frame order, as one sequential pass would add them (the same bits at any thread count).
DetectionTruthSummary SumDetectionTruth(const std::vector<DetectionTruthFrame>& parts) {
  DetectionTruthSummary s;
  std::vector<double> offsets, sigmas;  // sigmas: the detector's sigma_offset_px of the line each offset sample measures
  double offset2 = 0.0, outward_sum = 0.0, sigma2 = 0.0;
  for (const DetectionTruthFrame& p : parts) {
    s.frames += p.counted;
    s.observed += p.observed, s.visible += p.visible, s.visible_found += p.visible_found;
    s.fully_visible += p.fully_visible, s.strong += p.strong, s.strong_found += p.strong_found, s.hidden += p.hidden;
    s.ok_on_occluded += p.ok_on_occluded, s.ok_on_out_of_view += p.ok_on_out_of_view;
    for (const std::string& why : p.strong_missed) ++s.strong_missed[why];
    for (const double sigma : p.sigmas) {
      sigmas.push_back(sigma);
      sigma2 += sigma * sigma;
    }
    for (const auto& [best, outward] : p.offsets) {
      offsets.push_back(best);
      offset2 += best * best;
      outward_sum += outward;
    }
  }
  s.offset_samples = static_cast<int>(offsets.size());
  if (!offsets.empty()) {
    s.offset_rms_px = std::sqrt(offset2 / static_cast<double>(offsets.size()));
    s.offset_max_px = *std::max_element(offsets.begin(), offsets.end());
    s.offset_median_px = Median(offsets);
    s.offset_mean_outward_px = outward_sum / static_cast<double>(offsets.size());
  }
  if (!sigmas.empty()) {
    s.sigma_offset_rms_px = std::sqrt(sigma2 / static_cast<double>(sigmas.size()));
    s.sigma_offset_median_px = Median(sigmas);
  }
  return s;
}

}  // namespace sgcal
