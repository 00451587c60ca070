// The command line's surface: a man page per command that names the
// command's flags (packaging/man), the bash completion offering commands and
// flags (packaging/completion, run in bash), `s2c --version` with the source
// revision, and unknown commands refused with exit code 2 even with --help.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/cli.h"

namespace fs = std::filesystem;
using s2c::test::lines;
using s2c::test::run;

namespace {

std::string sh(const std::string& cmd, int* code = nullptr) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  if (code) *code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return out;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// "config show" for each command (s2c completion commands).
std::vector<std::string> command_paths() {
  auto r = run("completion commands");
  EXPECT_EQ(r.code, 0) << r.out;
  std::vector<std::string> paths;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);)
    if (auto tab = line.find('\t'); tab != std::string::npos) paths.push_back(line.substr(0, tab));
  return paths;
}

std::set<std::string> long_flags(const std::string& help) {
  std::set<std::string> f;
  static const std::regex re("--[a-z][a-z0-9-]*");
  for (auto it = std::sregex_iterator(help.begin(), help.end(), re); it != std::sregex_iterator(); ++it)
    f.insert(it->str());
  return f;
}

// The completions bash offers for the words typed so far (the last is the one being completed).
std::vector<std::string> complete(const std::vector<std::string>& words) {
  std::string arr;
  for (const auto& w : words) arr += " " + quote(w);
  const std::string script = "source " + quote(S2C_COMPLETION) + "; COMP_WORDS=(" + arr +
                             "); COMP_CWORD=" + std::to_string(words.size() - 1) +
                             "; _s2c; printf '%s\\n' \"${COMPREPLY[@]}\"";
  int code = -1;
  const std::string out = sh("bash -c " + quote(script), &code);
  EXPECT_EQ(code, 0) << out;
  std::vector<std::string> v;
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) v.push_back(l);
  return v;
}
bool has(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

}  // namespace

TEST(Manuals, OnePagePerCommandNamingItsFlags) {
  const auto paths = command_paths();
  ASSERT_GT(paths.size(), 15u);
  EXPECT_TRUE(std::find(paths.begin(), paths.end(), "ckpt export") != paths.end());
  std::vector<std::string> all = paths;
  all.insert(all.begin(), "");
  for (const auto& path : all) {
    std::string name = path.empty() ? "s2c" : "s2c-";
    for (char c : path) name += c == ' ' ? '-' : c;
    const fs::path page = fs::path(S2C_MAN_DIR) / (name + ".1.gz");
    ASSERT_TRUE(fs::exists(page)) << page;
    int code = -1;
    std::string man = sh("gzip -dc " + quote(page.string()), &code);
    ASSERT_EQ(code, 0) << man;
    man = std::regex_replace(man, std::regex(R"(\\-)"), "-");  // roff's escaped hyphens
    EXPECT_NE(man.find(".TH " + [&] {
                std::string u = name;
                for (char& c : u) c = char(std::toupper(static_cast<unsigned char>(c)));
                return u;
              }()),
              std::string::npos)
        << page;
    const auto help = run(path + " --help");
    ASSERT_EQ(help.code, 0) << path << ": " << help.out;
    const auto flags = long_flags(help.out);
    EXPECT_FALSE(flags.empty()) << path;
    for (const auto& f : flags) EXPECT_NE(man.find(f), std::string::npos) << page << " does not mention " << f;
  }
}

TEST(Manuals, TopPageListsTheCommands) {
  std::string man = sh("gzip -dc " + quote(std::string(S2C_MAN_DIR) + "/s2c.1.gz"));
  for (const char* c : {"ckpt", "console", "train", "synthesize", "completion"})
    EXPECT_NE(man.find(c), std::string::npos) << c;
}

TEST(Completion, OffersCommandsAndFlagsAtEachLevel) {
  EXPECT_TRUE(has(complete({"s2c", "ck"}), "ckpt"));
  EXPECT_TRUE(has(complete({"s2c", "con"}), "console"));
  EXPECT_TRUE(has(complete({"s2c", "con"}), "config"));
  EXPECT_TRUE(has(complete({"s2c", "--ver"}), "--version"));
  EXPECT_TRUE(has(complete({"s2c", "ckpt", "ex"}), "export"));
  const auto flags = complete({"s2c", "ckpt", "export", "policy.ckpt", "--"});
  EXPECT_TRUE(has(flags, "--format")) << flags.size();
  EXPECT_TRUE(has(flags, "--out"));
  EXPECT_FALSE(has(flags, "--lcm")) << "only the typed command's flags";
  EXPECT_TRUE(has(complete({"s2c", "console", "--du"}), "--duration"));
  EXPECT_TRUE(has(complete({"s2c", "config", "sh"}), "show"));
  // After a flag that takes a value: file names.
  const fs::path dir = fs::temp_directory_path() / "s2c_completion_test";
  fs::create_directories(dir);
  std::fclose(std::fopen((dir / "trial_store.db").string().c_str(), "w"));
  const auto files = complete({"s2c", "trials", "--store", (dir / "trial_").string()});
  EXPECT_TRUE(has(files, (dir / "trial_store.db").string())) << files.size();
  // The script registers itself for s2c.
  int code = -1;
  const std::string reg = sh("bash -c " + quote("source " + quote(S2C_COMPLETION) + "; complete -p s2c"), &code);
  EXPECT_EQ(code, 0) << reg;
  EXPECT_NE(reg.find("-F _s2c"), std::string::npos) << reg;
}

TEST(Cli, VersionPrintsTheSourceRevision) {
  const auto r = run("--version");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(^s2c [0-9]+\.[0-9]+\.[0-9]+ \(revision [A-Za-z0-9._+-]+\))")))
      << r.out;
  // In a git checkout, the revision names a commit of this repository
  // (git describe: HASH, TAG-N-gHASH, either with -dirty). Not compared with
  // HEAD: a commit made after the build would fail that.
  if (fs::exists(fs::path(S2C_SOURCE_DIR) / ".git")) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(revision (?:.*-g)?([0-9a-f]{7,40})(?:-dirty)?\))")))
        << r.out;
    int code = -1;
    const std::string type = sh("git -C " + quote(S2C_SOURCE_DIR) + " cat-file -t " + m[1].str(), &code);
    EXPECT_EQ(type, "commit\n") << r.out;
  }
}

TEST(Cli, UnknownCommandExitsTwoWithOrWithoutHelp) {
  // Regression: `s2c NOSUCH --help` printed the top-level help and exited 0.
  for (const char* args : {"NOSUCH", "NOSUCH --help", "NOSUCH -h", "ckpt NOSUCH", "ckpt NOSUCH --help",
                           "config NOSUCH --help"}) {
    const auto r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find("unknown command 'NOSUCH'"), std::string::npos) << args << ": " << r.out;
  }
  EXPECT_NE(run("NOSUCH --help").out.find("of 's2c' (one of: "), std::string::npos);
  EXPECT_NE(run("ckpt NOSUCH").out.find("of 's2c ckpt' (one of: inspect, export)"), std::string::npos);
  // Known commands still print their help and exit 0; a positional argument is not a command word.
  EXPECT_EQ(run("--help").code, 0);
  EXPECT_EQ(run("ckpt --help").code, 0);
  EXPECT_EQ(run("ckpt inspect --help").code, 0);
  const auto r = run("ckpt inspect NOSUCH.ckpt");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("NOSUCH.ckpt"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("unknown command"), std::string::npos) << r.out;
}
