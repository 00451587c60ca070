// `s2c bench SUITE`: micro-benchmark suites on Google Benchmark.
//
// A suite is one function in its own file, app/bench_NAME.cpp, returning a
// BenchSuite. To add one: write `BenchSuite bench_NAME();` there, declare it
// below, and add it to the list in app/cmd_bench.cpp (one line each).
// cmd_bench.cpp gives every suite the same flags (--filter, --min-time,
// --repetitions, --json, and any --benchmark_* flag passed through), runs the
// registered benchmarks, and hands the measured results to the suite's
// summarize function (for goal checks and ratios against a reference).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace s2c::app {

// One measured benchmark (the median when repetitions were asked for).
struct BenchResult {
  std::string name;                         // e.g. "nn/step_b4096/threads:1"
  double seconds = 0;                       // real (wall-clock) time per iteration
  double cpu_seconds = 0;                   // CPU time of the benchmark's own thread per iteration
  double iterations = 0;
  std::map<std::string, double> counters;   // user counters (e.g. "GFLOP/s")
};
using BenchResults = std::vector<BenchResult>;

// The result whose name is `name` or starts with `name` + "/" (nullptr if absent).
const BenchResult* find_result(const BenchResults& results, std::string_view name);

struct BenchSuite {
  std::string name;     // subcommand: `s2c bench NAME`
  std::string help;     // one line for `s2c bench --help`
  std::string details;  // footer of `s2c bench NAME --help`: what is measured, goals
  // Adds suite-specific flags to the suite's subcommand (optional).
  std::function<void(CLI::App& cmd)> add_options;
  // Registers the suite's benchmarks (benchmark::RegisterBenchmark), after parsing.
  std::function<void()> register_benchmarks;
  // Prints a summary from the results (optional).
  std::function<void(const BenchResults& results)> summarize;
};

// Suites (one line per suite; each defined in app/bench_NAME.cpp).
BenchSuite bench_nn();
BenchSuite bench_render();
BenchSuite bench_console();
BenchSuite bench_env();
BenchSuite bench_filter();
BenchSuite bench_walker();
BenchSuite bench_tracker();

}  // namespace s2c::app
