// Figures for the report, drawn by gnuplot (Debian package gnuplot-nox): each
// figure is a generated gnuplot script plus its data files, written next to
// the PNG so a reader can rerun or restyle it (`cd figures && gnuplot X.gp`).
// The builders are pure (data in, script text out); render_figures writes the
// files and runs gnuplot as a subprocess, failing with a clear error when it
// is missing or fails. PNGs appear atomically (rendered to a temporary name,
// then renamed).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "training/eval/curves.h"

namespace s2c::eval {

struct Figure {
  std::string name;    // PNG and script base name: NAME.png, NAME.gp
  std::string script;  // gnuplot commands; reads its data files by relative name
  std::vector<std::pair<std::string, std::string>> data;  // (file name, contents)
};

// A colour per method (the paper's palette for its five methods; † variants
// share their base method's colour), as 0xRRGGBB.
unsigned method_color(const std::string& method);

// Square heat map with the value (in %) printed in every cell; NaN cells are
// left blank. values[r][c] in [0, 1], rows drawn top to bottom.
Figure heatmap_figure(const std::string& name, const std::string& title,
                      const std::vector<std::string>& methods,
                      const std::vector<std::vector<double>>& values, const std::string& row_label,
                      const std::string& col_label, const std::string& cb_label);

// Bars (one per method) with error bars from lo to hi and the value printed
// above each bar.
struct Bar {
  std::string method;
  double value, lo, hi;
};
Figure bar_figure(const std::string& name, const std::string& title, const std::string& ylabel,
                  const std::vector<Bar>& bars, const std::string& error_label, int value_digits);

// One point per method at (x, y) with error bars ±dx, ±dy and a label placed
// to avoid the other labels (x and y in %).
struct ScatterPoint {
  std::string method;
  double x, y, dx, dy;
};
Figure scatter_figure(const std::string& name, const std::string& title, const std::string& xlabel,
                      const std::string& ylabel, const std::vector<ScatterPoint>& points);

// Win rate and safe rate against environment steps, one line per method with
// a mean ± std band over seeds (two panels side by side).
Figure curves_figure(const std::string& name, const std::string& title,
                     const std::vector<CurveBand>& bands);

// Writes every figure's data files and script into `dir`, runs
// `gnuplot` (program name or path) on each script and returns the PNG paths.
// Throws std::runtime_error when gnuplot cannot be run or fails (naming the
// script and quoting gnuplot's first error line).
std::vector<std::string> render_figures(const std::vector<Figure>& figures, const std::string& dir,
                                        const std::string& gnuplot = "gnuplot");

// Whether `gnuplot` can be run at all (gnuplot --version succeeds).
bool gnuplot_available(const std::string& gnuplot = "gnuplot");

}  // namespace s2c::eval
