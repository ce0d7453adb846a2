#include "adit/server/comparison_figure.hpp"

#include "adit/server/markup.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace adit::server {
namespace {

constexpr double kWidth = 960.0;
constexpr double kLeft = 70.0;  // room for the y tick labels
constexpr double kRight = 20.0;
constexpr double kTop = 84.0;     // title and legend
constexpr double kPanel = 190.0;  // height of one panel's plot area
constexpr double kGap = 55.0;     // between panels: the x tick labels and the next title
constexpr double kBottom = 45.0;
constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};

std::string num(double v, int digits = 1) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

// A round tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over `range`.
double tick_step(double range, double target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  return (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
}

int digits_for(double step) {
  return step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
}

// One run's inspecting samples: (s since the first of them, sample).
using Series = std::vector<std::pair<double, const core::ProgressSample*>>;

Series inspecting(const ComparedRun& run) {
  Series out;
  for (const auto& p : run.samples) {
    if (p.phase != core::TaskPhase::kInspecting) continue;
    const double t0 = out.empty() ? p.stamp_s : out.front().second->stamp_s;
    out.emplace_back(p.stamp_s - t0, &p);
  }
  return out;
}

class Figure {
 public:
  Figure(double t_max, double height) : t_max_(t_max) {
    out_ << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(kWidth, 0) << "\" height=\""
         << num(height, 0) << "\" viewBox=\"0 0 " << num(kWidth, 0) << ' ' << num(height, 0)
         << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
         << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  }

  std::ostringstream& out() { return out_; }

  // Starts panel `index` over y in [lo, hi]: frame, grid, ticks, titles, clip region.
  void panel(int index, const std::string& title, const std::string& unit, double lo, double hi) {
    top_ = kTop + index * (kPanel + kGap);
    lo_ = lo;
    hi_ = hi;
    clip_ = "clip" + std::to_string(index);
    const double w = kWidth - kLeft - kRight;
    out_ << "<clipPath id=\"" << clip_ << "\"><rect x=\"" << num(kLeft) << "\" y=\"" << num(top_)
         << "\" width=\"" << num(w) << "\" height=\"" << num(kPanel) << "\"/></clipPath>\n";
    out_ << "<text x=\"" << num(kLeft) << "\" y=\"" << num(top_ - 8) << "\" font-size=\"13\""
         << " font-weight=\"bold\">" << markup_escape(title) << "</text>\n";
    const double ys = tick_step(hi - lo, 5.0);
    for (double y = std::ceil(lo / ys) * ys; y <= hi + 1e-9; y += ys) {
      out_ << "<line x1=\"" << num(kLeft) << "\" x2=\"" << num(kLeft + w) << "\" y1=\""
           << num(py(y)) << "\" y2=\"" << num(py(y)) << "\" stroke=\"#e5e5e5\"/>"
           << "<text x=\"" << num(kLeft - 6) << "\" y=\"" << num(py(y) + 4)
           << "\" text-anchor=\"end\">" << num(y, digits_for(ys)) << "</text>\n";
    }
    const double xs = tick_step(t_max_, 10.0);
    for (double x = 0.0; x <= t_max_ + 1e-9; x += xs) {
      out_ << "<line x1=\"" << num(px(x)) << "\" x2=\"" << num(px(x)) << "\" y1=\"" << num(top_)
           << "\" y2=\"" << num(top_ + kPanel) << "\" stroke=\"#f0f0f0\"/>"
           << "<text x=\"" << num(px(x)) << "\" y=\"" << num(top_ + kPanel + 15)
           << "\" text-anchor=\"middle\">" << num(x, digits_for(xs)) << "</text>\n";
    }
    out_ << "<rect x=\"" << num(kLeft) << "\" y=\"" << num(top_) << "\" width=\"" << num(w)
         << "\" height=\"" << num(kPanel) << "\" fill=\"none\" stroke=\"#444\"/>\n";
    out_ << "<text transform=\"translate(" << num(kLeft - 48) << ' ' << num(top_ + kPanel / 2)
         << ") rotate(-90)\" text-anchor=\"middle\">" << markup_escape(unit) << "</text>\n";
    out_ << "<text x=\"" << num(kWidth - kRight) << "\" y=\"" << num(top_ + kPanel + 30)
         << "\" text-anchor=\"end\">inspection time (s)</text>\n";
  }

  // A horizontal line at y across the panel, with a label at its right end.
  void level(double y, const std::string& colour, const std::string& label) {
    out_ << "<line x1=\"" << num(kLeft) << "\" x2=\"" << num(kWidth - kRight) << "\" y1=\""
         << num(py(y)) << "\" y2=\"" << num(py(y)) << "\" stroke=\"" << colour
         << "\" stroke-dasharray=\"6 4\"/>"
         << "<text x=\"" << num(kWidth - kRight - 4) << "\" y=\"" << num(py(y) + 14)
         << "\" text-anchor=\"end\" fill=\"" << colour << "\">" << markup_escape(label)
         << "</text>\n";
  }

  // A band between y0 and y1 across the panel.
  void band(double y0, double y1, const std::string& colour) {
    out_ << "<rect x=\"" << num(kLeft) << "\" y=\"" << num(py(y1)) << "\" width=\""
         << num(kWidth - kLeft - kRight) << "\" height=\"" << num(py(y0) - py(y1)) << "\" fill=\""
         << colour << "\" fill-opacity=\"0.18\" clip-path=\"url(#" << clip_ << ")\"/>\n";
  }

  // A vertical marker at time t with a label.
  void marker(double t, const std::string& colour, const std::string& label, int row) {
    out_ << "<line x1=\"" << num(px(t)) << "\" x2=\"" << num(px(t)) << "\" y1=\"" << num(top_)
         << "\" y2=\"" << num(top_ + kPanel) << "\" stroke=\"" << colour
         << "\" stroke-dasharray=\"2 3\"/>"
         << "<text x=\"" << num(px(t) + 4) << "\" y=\"" << num(top_ + 14 + 14 * row) << "\" fill=\""
         << colour << "\">" << markup_escape(label) << "</text>\n";
  }

  // The series' value as a line; NaN breaks it.
  void line(const Series& series, const std::function<double(const core::ProgressSample&)>& value,
            const std::string& colour) {
    std::ostringstream d;
    bool pen_down = false;
    for (const auto& [t, p] : series) {
      const double v = value(*p);
      if (!std::isfinite(v)) {
        pen_down = false;
        continue;
      }
      d << (pen_down ? 'L' : 'M') << num(px(t)) << ' ' << num(py(std::clamp(v, lo_, hi_))) << ' ';
      pen_down = true;
    }
    out_ << "<path d=\"" << d.str() << "\" fill=\"none\" stroke=\"" << colour
         << "\" stroke-width=\"1.6\" clip-path=\"url(#" << clip_ << ")\"/>\n";
  }

  std::string finish() {
    out_ << "</svg>\n";
    return out_.str();
  }

 private:
  [[nodiscard]] double px(double t) const { return kLeft + t / t_max_ * (kWidth - kLeft - kRight); }
  [[nodiscard]] double py(double y) const {
    return top_ + kPanel - (y - lo_) / (hi_ - lo_) * kPanel;
  }

  std::ostringstream out_;
  double t_max_;
  double top_{kTop};
  double lo_{0.0};
  double hi_{1.0};
  std::string clip_;
};

}  // namespace

std::string comparison_svg(const std::vector<ComparedRun>& runs, const std::string& title) {
  if (runs.empty()) throw std::invalid_argument("comparison_svg: no runs; accepted: one or more");
  const RunSummary& first = runs.front().summary;
  const double band = first.error_threshold;
  std::vector<Series> series;
  double t_max = 0.0;
  double r_max = first.d_view + band;
  for (const auto& run : runs) {
    series.push_back(inspecting(run));
    if (!series.back().empty()) t_max = std::max(t_max, series.back().back().first);
    for (const auto& [t, p] : series.back()) {
      if (std::isfinite(p->viewing_distance)) r_max = std::max(r_max, p->viewing_distance);
    }
  }
  if (!(t_max > 0.0)) t_max = 1.0;
  const double r_step = tick_step(r_max * 1.1, 5.0);
  const double r_hi = std::ceil(r_max * 1.1 / r_step) * r_step;
  const auto colour = [](std::size_t i) { return std::string(kColours[i % std::size(kColours)]); };

  Figure f(t_max, kTop + 3 * kPanel + 2 * kGap + kBottom);
  f.out() << "<title>" << markup_escape(title) << "</title>\n"
          << "<text x=\"" << num(kLeft) << "\" y=\"24\" font-size=\"16\" font-weight=\"bold\">"
          << markup_escape(title) << "</text>\n";
  double x = kLeft;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunSummary& s = runs[i].summary;
    const std::string label =
        s.label + " (" +
        (std::isfinite(s.settle_time_s)
             ? "below " + num(band, 2) + " m after " + num(s.settle_time_s) + " s"
             : "never below " + num(band, 2) + " m") +
        ", mean utility " + num(s.mean_utility, 3) + ")";
    f.out() << "<line x1=\"" << num(x) << "\" x2=\"" << num(x + 24) << "\" y1=\"42\" y2=\"42\""
            << " stroke=\"" << colour(i) << "\" stroke-width=\"3\"/>"
            << "<text x=\"" << num(x + 30) << "\" y=\"46\">" << markup_escape(label) << "</text>\n";
    x += 40.0 + 6.5 * static_cast<double>(label.size());
  }

  f.panel(0, "Viewing distance r vs d_view (band: +-" + num(band, 2) + " m)", "m", 0.0, r_hi);
  f.band(first.d_view - band, first.d_view + band, "#2ca02c");
  f.level(first.d_view, "#2ca02c", "d_view = " + num(first.d_view, 2) + " m");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    f.line(
        series[i], [](const core::ProgressSample& p) { return p.viewing_distance; }, colour(i));
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunSummary& s = runs[i].summary;
    if (std::isfinite(s.settle_time_s)) {
      f.marker(s.settle_time_s, colour(i), s.label + ": " + num(s.settle_time_s) + " s",
               static_cast<int>(i));
    }
  }

  f.panel(1, "Deviation score Gamma_s vs threshold Gamma_t", "Gamma_s", 0.0, 1.0);
  f.level(first.deviation_threshold, "#555", "Gamma_t = " + num(first.deviation_threshold, 2));
  for (std::size_t i = 0; i < runs.size(); ++i) {
    f.line(
        series[i], [](const core::ProgressSample& p) { return p.gamma_s; }, colour(i));
  }

  f.panel(2, "Viewpoint utility", "utility", 0.0, 1.0);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    f.line(
        series[i], [](const core::ProgressSample& p) { return p.utility; }, colour(i));
  }
  return f.finish();
}

}  // namespace adit::server
