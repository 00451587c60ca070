// `s2c bench`: runs one benchmark suite (app/bench_NAME.cpp, registered in
// the list below) on Google Benchmark and prints the suite's summary.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "app/bench.h"
#include "app/commands.h"
#include "backend/base/error.h"

namespace s2c::app {

namespace {

// Every suite, in the order `s2c bench --help` lists them.
const std::vector<BenchSuite (*)()> kSuites = {
    bench_nn,
    bench_render,
    bench_console,
    bench_env,
    bench_filter,
    bench_walker,
    bench_tracker,
};

struct BenchFlags {
  std::string filter, json;
  double min_time = 0;
  int repetitions = 0;
};

// Console output as usual, and a copy of every run for the summary.
class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(OutputOptions o) : ConsoleReporter(o) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) {
        errors_ = true;
        continue;
      }
      const bool aggregate = r.run_type == Run::RT_Aggregate;
      if (aggregate && r.aggregate_name != "median") continue;
      BenchResult res;
      res.name = r.run_name.str();
      res.seconds = r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      res.cpu_seconds = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      res.iterations = double(r.iterations);
      for (const auto& [k, c] : r.counters) res.counters[k] = c.value;
      // The first repetition stands in until the median of all arrives.
      auto same = std::find_if(results_.begin(), results_.end(), [&](const BenchResult& x) { return x.name == res.name; });
      if (same == results_.end())
        results_.push_back(std::move(res));
      else if (aggregate)
        *same = std::move(res);
    }
  }
  const BenchResults& results() const { return results_; }
  bool errors() const { return errors_; }

 private:
  BenchResults results_;
  bool errors_ = false;
};

void run_suite(const BenchSuite& suite, const BenchFlags& f, const std::vector<std::string>& extras) {
  std::vector<std::string> args = {"s2c bench " + suite.name};
  for (const std::string& e : extras) {
    if (e.rfind("--benchmark_", 0) != 0)
      throw_input("s2c bench " + suite.name, "argument", e,
                  "expected a flag of this command or a Google Benchmark --benchmark_* flag");
    args.push_back(e);
  }
  if (!f.filter.empty()) args.push_back("--benchmark_filter=" + f.filter);
  if (f.min_time > 0) args.push_back("--benchmark_min_time=" + std::to_string(f.min_time));
  if (f.repetitions > 0) args.push_back("--benchmark_repetitions=" + std::to_string(f.repetitions));
  if (!f.json.empty()) {
    args.push_back("--benchmark_out=" + f.json);
    args.push_back("--benchmark_out_format=json");
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = int(args.size());
  benchmark::Initialize(&argc, argv.data());
  if (benchmark::ReportUnrecognizedArguments(argc, argv.data()))
    throw_input("s2c bench " + suite.name, "argument", argc > 1 ? argv[1] : "", "not a Google Benchmark flag");

  benchmark::ClearRegisteredBenchmarks();
  suite.register_benchmarks();
  const int opts = (isatty(STDOUT_FILENO) ? benchmark::ConsoleReporter::OO_Color : 0) |
                   benchmark::ConsoleReporter::OO_Tabular;
  CapturingReporter reporter{benchmark::ConsoleReporter::OutputOptions(opts)};
  const size_t ran = benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  if (ran == 0) throw_input("s2c bench " + suite.name, "--filter", f.filter, "matched no benchmark");
  std::fflush(stdout);
  if (suite.summarize) suite.summarize(reporter.results());
  if (reporter.errors()) set_exit_code(1);
}

}  // namespace

const BenchResult* find_result(const BenchResults& results, std::string_view name) {
  for (const BenchResult& r : results) {
    const std::string_view n = r.name;
    if (n == name || (n.size() > name.size() && n.substr(0, name.size()) == name && n[name.size()] == '/'))
      return &r;
  }
  return nullptr;
}

void add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Micro-benchmarks of the building blocks (Google Benchmark)");
  bench->footer(
      "Micro-benchmarks of the building blocks, one suite per subcommand.\n"
      "Each prints Google Benchmark's table, then a summary with the goals and a\n"
      "reference measured in the same run (so ratios mean something on a busy machine).\n"
      "Record results in docs/BENCHMARKS.md.");
  bench->require_subcommand(1);
  for (auto make : kSuites) {
    auto suite = std::make_shared<BenchSuite>(make());
    auto flags = std::make_shared<BenchFlags>();
    CLI::App* cmd = bench->add_subcommand(suite->name, suite->help);
    cmd->allow_extras();
    cmd->add_option("--filter", flags->filter, "regular expression: run only the matching benchmarks");
    cmd->add_option("--min-time", flags->min_time, "minimum seconds per benchmark (Google Benchmark's default 0.5)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--repetitions", flags->repetitions, "repeat each benchmark N times and report mean/median/stddev")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--json", flags->json, "also write all results as JSON to FILE");
    if (suite->add_options) suite->add_options(*cmd);
    cmd->footer(suite->details +
                "\n\nAny --benchmark_* flag of Google Benchmark passes through, e.g.\n"
                "  --benchmark_list_tests=true  --benchmark_time_unit=us  --benchmark_enable_random_interleaving=true");
    cmd->callback([suite, flags, cmd] { run_suite(*suite, *flags, cmd->remaining()); });
  }
}

}  // namespace s2c::app
