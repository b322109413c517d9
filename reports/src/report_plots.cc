#include "report_plots.h"

#include "stereobench/host/metrics.h"
#include "stereobench/reports/plot.h"

#include <algorithm>
#include <cmath>

namespace stereobench::report_internal {
namespace {

// A plot in the report's format, and as PNG for report.html.
template <class P>
ReportPlot MakePlot(const std::string& title, const std::string& stem, const P& plot,
                    PlotFormat format) {
  ReportPlot p;
  p.title = title;
  p.file = "plots/" + stem + "." + PlotFormatExtension(format);
  p.png = plot.Encode(PlotFormat::kPng);
  p.bytes = format == PlotFormat::kPng ? p.png : plot.Encode(format);
  return p;
}

}  // namespace

void AddPlots(const ReportContext& c, ExperimentReport* report) {
  const ExperimentConfig& ex = c.experiment();
  const PlotFormat format = c.options().plot_format;
  // Translation error over time, no alignment beyond the common start (the robot-frame files).
  struct ErrorSeries {
    std::vector<double> t_s, error_m, x, y;
  };
  const auto errors_of = [](const RunData& d) {
    ErrorSeries e;
    const Association a = AssociateByTime(d.gt, d.est);
    const int64_t t0 = d.gt.front().t_ns;
    for (const auto& [gi, ei] : a.pairs) {
      e.t_s.push_back((d.gt[gi].t_ns - t0) * 1e-9);
      e.error_m.push_back((d.est[ei].pose.translation() - d.gt[gi].pose.translation()).norm());
      e.x.push_back(d.est[ei].pose.translation().x());
      e.y.push_back(d.est[ei].pose.translation().y());
    }
    return e;
  };
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    const std::string& label = ex.sequences[s].label;
    const std::string file_label = ex.sequences[s].dir_name;
    const RunData* truth = c.AnyWithGroundTruth(s);

    PlotOptions o;
    o.title = "Trajectories, " + label + " (top-down, common start)";
    o.x_label = "x [m]";
    o.y_label = "y [m]";
    o.equal_axes = true;
    LinePlot trajectories(o);
    LineSeries gt_series{"ground truth", {}, {}};
    gt_series.color = cv::Scalar(0, 0, 0);
    gt_series.dashed = true;
    if (truth != nullptr) {
      for (const TimedPose& p : truth->gt) {
        gt_series.x.push_back(p.pose.translation().x());
        gt_series.y.push_back(p.pose.translation().y());
      }
      trajectories.AddSeries(gt_series);
    }
    PlotOptions eo;
    eo.title = "Translation error, " + label + " (no alignment beyond the common start)";
    eo.x_label = "t [s]";
    eo.y_label = "error [m]";
    eo.y_from_zero = true;
    LinePlot errors(eo);
    PlotOptions mo;
    mo.title = "Stereo-matched features per frame, " + label;
    mo.x_label = "frame";
    mo.y_label = "features";
    mo.y_from_zero = true;
    LinePlot matched(mo);
    bool any_matched = false;
    std::vector<ReportPlot> colored;
    for (size_t v = 0; v < ex.variants.size(); ++v) {
      const RunData* d = c.FirstData(v, s);
      if (d == nullptr) continue;
      const cv::Scalar color = PlotColor(v);
      LineSeries est{ex.variants[v].label, {}, {}, color};
      for (const TimedPose& p : d->est) {
        est.x.push_back(p.pose.translation().x());
        est.y.push_back(p.pose.translation().y());
      }
      trajectories.AddSeries(std::move(est));
      if (!d->gt.empty()) {
        const ErrorSeries es = errors_of(*d);
        // evo's APE plot: the error, its mean (dashed), median (dotted) and mean +- std (band).
        std::vector<double> finite = es.error_m;
        const double mean = Mean(finite), sd = PopulationStd(finite);
        const double median = Percentile(finite, 50);
        if (std::isfinite(mean)) {
          errors.AddBand({"", mean - sd, mean + sd, color});
          errors.AddLine({"", mean, color, HorizontalLine::kDashed});
          errors.AddLine({"", median, color, HorizontalLine::kDotted});
        }
        errors.AddSeries({ex.variants[v].label, es.t_s, es.error_m, color});
        // evo's trajectory coloured by the error.
        PlotOptions co = o;
        co.title = ex.variants[v].label + " on " + label + ", coloured by the translation error";
        co.colorbar_label = "error [m]";
        LinePlot by_error(co);
        if (truth != nullptr) by_error.AddSeries(gt_series);
        LineSeries c{ex.variants[v].label, es.x, es.y};
        c.values = es.error_m;
        c.thickness_px = 3;
        by_error.AddSeries(std::move(c));
        colored.push_back(MakePlot(co.title,
                                   "trajectory-error-" + ex.variants[v].dir_name + "-" + file_label,
                                   by_error, format));
      }
      if (c.HasStereo(v)) {
        if (const std::vector<double>* c = d->frames.Find(frames_csv::kMatched)) {
          LineSeries m{ex.variants[v].label, {}, *c, color};
          for (size_t i = 0; i < c->size(); ++i) m.x.push_back(static_cast<double>(i));
          matched.AddSeries(std::move(m));
          any_matched = true;
        }
      }
    }
    if (truth != nullptr) {
      // The key of the lines that carry no name of their own.
      errors.AddLine({"mean (dashed)", kNaN, cv::Scalar(90, 90, 90), HorizontalLine::kDashed});
      errors.AddLine({"median (dotted)", kNaN, cv::Scalar(90, 90, 90), HorizontalLine::kDotted});
      errors.AddBand({"mean +- std", kNaN, kNaN, cv::Scalar(90, 90, 90)});
    }
    report->plots.push_back(MakePlot(o.title, "trajectories-" + file_label, trajectories, format));
    for (ReportPlot& p : colored) report->plots.push_back(std::move(p));
    if (truth != nullptr) {
      report->plots.push_back(MakePlot(eo.title, "errors-" + file_label, errors, format));
    }
    if (any_matched) {
      report->plots.push_back(MakePlot(mo.title, "matched-" + file_label, matched, format));
    }
  }

  // Box plots over every (sequence, repeat) run of a variant.
  for (int which = 0; which < 2; ++which) {
    PlotOptions xo;
    xo.title = which == 0 ? "ATE translation RMSE over sequences and repeats (SE(3) aligned)"
                          : "RPE translation RMSE over 1 frame, over sequences and repeats";
    xo.y_label = which == 0 ? "ATE RMSE [m]" : "RPE RMSE [m]";
    xo.y_from_zero = true;
    BoxPlot box(xo);
    size_t values = 0;
    for (size_t v = 0; v < ex.variants.size(); ++v) {
      BoxGroup g{ex.variants[v].label, {}, PlotColor(v)};
      for (size_t s = 0; s < ex.sequences.size(); ++s) {
        for (int rep = 0; rep < c.repeats(); ++rep) {
          const RunData* d = c.Data(v, s, rep);
          if (d == nullptr) continue;
          if (which == 0 && d->ate) g.values.push_back(d->ate->translation_m.rmse);
          if (which == 1 && d->rpe) g.values.push_back(d->rpe->translation_m.rmse);
        }
      }
      values += g.values.size();
      box.AddGroup(std::move(g));
    }
    if (values > 0) {
      report->plots.push_back(MakePlot(xo.title, which == 0 ? "box-ate" : "box-rpe", box, format));
    }
  }

  // Mean time per stage (the means add up to the mean frame time, unlike medians).
  std::vector<std::string> categories;
  for (const ExperimentVariant& v : ex.variants) categories.push_back(v.label);
  PlotOptions bo;
  bo.title = "Mean time per stage (all frames of all sequences)";
  bo.y_label = "ms per frame";
  BarChart bars(categories, true, bo);
  for (size_t k = 0; k + 1 < std::size(kStageColumns); ++k) {
    BarSeries series{kStageNames[k], {}};
    for (size_t v = 0; v < ex.variants.size(); ++v) {
      std::vector<double> all;
      for (size_t s = 0; s < ex.sequences.size(); ++s) {
        for (int rep = 0; rep < c.repeats(); ++rep) {
          const RunData* d = c.Data(v, s, rep);
          if (d == nullptr) continue;
          if (const std::vector<double>* c = d->frames.Find(kStageColumns[k])) {
            all.insert(all.end(), c->begin(), c->end());
          }
        }
      }
      const double m = Mean(all);
      series.values.push_back(std::isfinite(m) ? std::max(0.0, m) : 0.0);
    }
    bars.AddSeries(std::move(series));
  }
  report->plots.push_back(MakePlot(bo.title, "time-per-stage", bars, format));
}

}  // namespace stereobench::report_internal
