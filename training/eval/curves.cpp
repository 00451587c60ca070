#include "training/eval/curves.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"

namespace s2c::eval {

const std::vector<std::string>& curve_columns() {
  static const std::vector<std::string> c = {"iteration", "env_steps", "mean_return", "win_rate",
                                             "safe_rate"};
  return c;
}

namespace {

bool parse_double(const std::string& s, double& out) {
  if (s.empty() || s == "nan" || s == "NaN") {
    out = kNaN;
    return true;
  }
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

TrainingCurve parse_training_curve(const std::string& text, const std::string& where,
                                   const std::string& method, int seed) {
  TrainingCurve c;
  c.method = method;
  c.seed = seed;
  c.path = where;
  auto rows = csv_parse(text);
  if (rows.empty()) throw_input(where + ":1", "header", "", "empty file; expected a training log header");
  const auto& header = rows[0];
  std::vector<int> col;
  for (const auto& name : curve_columns()) {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      std::string h;
      for (size_t i = 0; i < header.size(); ++i) h += (i ? "," : "") + header[i];
      throw_input(where + ":1", "header", h, "missing column '" + name + "'");
    }
    col.push_back(int(it - header.begin()));
  }
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& f = rows[r];
    // csv_parse drops blank lines, so the row index is the line number for
    // logs without quoted newlines.
    const std::string at = where + ":" + std::to_string(r + 1);
    if (f.size() != header.size())
      throw_input(at, "fields", std::to_string(f.size()),
                  "expected " + std::to_string(header.size()) + " fields like the header");
    CurvePoint p;
    double v[5];
    for (int k = 0; k < 5; ++k)
      if (!parse_double(f[col[k]], v[k]))
        throw_input(at, curve_columns()[k], f[col[k]], "expected a number");
    if (std::isnan(v[0]) || std::isnan(v[1]))
      throw_input(at, std::isnan(v[0]) ? "iteration" : "env_steps", f[col[std::isnan(v[0]) ? 0 : 1]],
                  "expected a number (not missing)");
    p.iteration = int64_t(v[0]);
    p.env_steps = v[1];
    p.mean_return = v[2];
    p.win_rate = v[3];
    p.safe_rate = v[4];
    c.points.push_back(p);
  }
  std::stable_sort(c.points.begin(), c.points.end(),
                   [](const CurvePoint& a, const CurvePoint& b) { return a.env_steps < b.env_steps; });
  return c;
}

TrainingCurve read_training_curve(const std::string& path, const std::string& method, int seed) {
  return parse_training_curve(read_file(path), path, method, seed);
}

std::vector<TrainingCurve> find_training_curves(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw_input("--curves", "curves", dir, "expected a folder of training logs");
  auto seed_of = [](const std::string& name, int& seed) {
    if (name.rfind("seed", 0) != 0 || name.size() == 4) return false;
    auto r = std::from_chars(name.data() + 4, name.data() + name.size(), seed);
    return r.ec == std::errc() && r.ptr == name.data() + name.size() && seed >= 0;
  };
  std::vector<TrainingCurve> out;
  for (const auto& m : fs::directory_iterator(dir)) {
    if (!m.is_directory()) continue;
    const std::string method = m.path().filename().string();
    for (const auto& e : fs::directory_iterator(m.path())) {
      int seed = 0;
      if (e.is_regular_file() && e.path().extension() == ".csv" && seed_of(e.path().stem().string(), seed))
        out.push_back(read_training_curve(e.path().string(), method, seed));
      else if (e.is_directory() && seed_of(e.path().filename().string(), seed) &&
               fs::is_regular_file(e.path() / "train.csv"))
        out.push_back(read_training_curve((e.path() / "train.csv").string(), method, seed));
    }
  }
  std::sort(out.begin(), out.end(), [](const TrainingCurve& a, const TrainingCurve& b) {
    return std::tie(a.method, a.seed, a.path) < std::tie(b.method, b.seed, b.path);
  });
  return out;
}

namespace {

// Linear interpolation of the finite values of `f` at env_steps x; NaN outside.
double interp(const std::vector<CurvePoint>& pts, double CurvePoint::*f, double x) {
  const CurvePoint* prev = nullptr;
  for (const auto& p : pts) {
    if (std::isnan(p.*f)) continue;
    if (p.env_steps == x) return p.*f;
    if (p.env_steps > x) {
      if (!prev) return kNaN;
      const double t = (x - prev->env_steps) / (p.env_steps - prev->env_steps);
      return prev->*f + t * (p.*f - prev->*f);
    }
    prev = &p;
  }
  return kNaN;
}

}  // namespace

std::vector<CurveBand> curve_bands(const std::vector<TrainingCurve>& curves, int points) {
  std::map<std::string, std::vector<const TrainingCurve*>> by;
  for (const auto& c : curves)
    if (!c.points.empty()) by[c.method].push_back(&c);
  std::vector<std::string> names;
  for (const auto& [m, v] : by) names.push_back(m);
  std::vector<CurveBand> out;
  points = std::max(points, 2);
  for (const auto& m : order_methods(names)) {
    const auto& cs = by[m];
    double lo_common = -1e300, hi_common = 1e300, lo_all = 1e300, hi_all = -1e300;
    for (const auto* c : cs) {
      lo_common = std::max(lo_common, c->points.front().env_steps);
      hi_common = std::min(hi_common, c->points.back().env_steps);
      lo_all = std::min(lo_all, c->points.front().env_steps);
      hi_all = std::max(hi_all, c->points.back().env_steps);
    }
    double lo = lo_common, hi = hi_common;
    if (!(lo < hi)) lo = lo_all, hi = hi_all;
    CurveBand b;
    b.method = m;
    b.seeds = int(cs.size());
    const int np = hi > lo ? points : 1;
    for (int k = 0; k < np; ++k) {
      const double x = np == 1 || k == 0 ? lo : k == np - 1 ? hi : lo + (hi - lo) * k / (np - 1);
      b.env_steps.push_back(x);
      std::vector<double> wr, sr, ret;
      for (const auto* c : cs) {
        wr.push_back(interp(c->points, &CurvePoint::win_rate, x));
        sr.push_back(interp(c->points, &CurvePoint::safe_rate, x));
        ret.push_back(interp(c->points, &CurvePoint::mean_return, x));
      }
      b.win_rate.push_back(mean_std(wr));
      b.safe_rate.push_back(mean_std(sr));
      b.mean_return.push_back(mean_std(ret));
    }
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace s2c::eval
