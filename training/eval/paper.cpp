#include "training/eval/paper.h"

namespace s2c::eval::paper {

// Table I of the paper (tab:main), transcribed: asymmetric WR, SR; symmetric WR, SR.
const std::vector<TableRow>& table1() {
  static const std::vector<TableRow> t = {
      {"s2c", {77.5, 2.8}, {87.9, 2.4}, {76.5, 2.0}, {90.0, 1.9}},
      {"et", {68.1, 12.5}, {69.7, 18.5}, {56.0, 8.7}, {84.2, 4.4}},
      {"nom", {51.4, 6.3}, {68.9, 8.6}, {52.8, 11.4}, {75.9, 10.8}},
      {"cpo", {22.3, 2.3}, {46.9, 5.2}, {37.6, 6.6}, {65.3, 5.7}},
      {"lag", {63.0, 12.9}, {67.6, 18.2}, {37.2, 6.3}, {69.1, 5.4}},
      {"et+f", {46.0, 3.4}, {69.1, 7.6}, {51.3, 5.5}, {87.6, 3.6}},
      {"nom+f", {41.6, 2.4}, {76.6, 3.0}, {53.5, 7.8}, {89.2, 5.2}},
      {"cpo+f", {30.6, 2.3}, {71.4, 4.4}, {40.5, 8.6}, {84.3, 7.6}},
      {"lag+f", {49.5, 5.0}, {75.7, 5.4}, {44.6, 7.9}, {91.5, 2.2}},
  };
  return t;
}

const TableRow* table1_row(const std::string& method) {
  for (const auto& r : table1())
    if (method == r.method) return &r;
  return nullptr;
}

std::optional<Cell> win_rate(const std::string& game, const std::string& method) {
  const TableRow* r = table1_row(method);
  if (!r) return std::nullopt;
  if (game == "symmetric") return r->sym_wr;
  if (game == "asymmetric") return r->asym_wr;
  return std::nullopt;
}

std::optional<Cell> safe_rate(const std::string& game, const std::string& method) {
  const TableRow* r = table1_row(method);
  if (!r) return std::nullopt;
  if (game == "symmetric") return r->sym_sr;
  if (game == "asymmetric") return r->asym_sr;
  return std::nullopt;
}

}  // namespace s2c::eval::paper
