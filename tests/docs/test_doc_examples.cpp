// Every shell example in README.md and docs/*.md that is tagged runnable
// (a fenced block opened by "```sh runnable", docs/DOCS.md) runs with the
// built s2c and exits 0, so the docs cannot drift from the program. Each
// block is its own test, named after its file and its place there
// (Docs/DocExample.CONSOLE_md_1). A block runs in bash with -e and pipefail,
// in a fresh scratch folder holding a link to the repository's assets/, with
// the built s2c first on PATH, under a 60 s limit.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Example {
  std::string file;  // "docs/CONSOLE.md"
  int line = 0;      // of the opening fence
  int ordinal = 0;   // 1, 2, ... within the file
  std::string code;
};

// How gtest names a block in its listing: "docs/CONSOLE.md:305".
void PrintTo(const Example& e, std::ostream* os) { *os << e.file << ":" << e.line; }

// The tag: the fence's info string is "sh runnable" (or "bash runnable").
bool runnable_fence(const std::string& line) {
  std::istringstream in(line.substr(3));
  std::string lang, tag;
  in >> lang >> tag;
  return (lang == "sh" || lang == "bash") && tag == "runnable";
}

std::vector<Example> read_examples(const std::string& rel) {
  std::vector<Example> out;
  std::ifstream in(fs::path(S2C_SOURCE_DIR) / rel);
  std::string line;
  int n = 0, ordinal = 0;
  bool inside = false, keep = false;
  Example cur;
  while (std::getline(in, line)) {
    ++n;
    const size_t indent = line.find_first_not_of(' ');
    const bool fence = indent != std::string::npos && line.compare(indent, 3, "```") == 0;
    if (!inside && fence) {
      inside = true;
      keep = runnable_fence(line.substr(indent));
      cur = Example{rel, n, 0, ""};
    } else if (inside && fence) {
      inside = false;
      if (keep) {
        cur.ordinal = ++ordinal;
        out.push_back(cur);
      }
    } else if (inside && keep) {
      cur.code += line + "\n";
    }
  }
  return out;
}

std::vector<std::string> doc_files() {
  std::vector<std::string> files = {"README.md"};
  for (const auto& e : fs::directory_iterator(fs::path(S2C_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md") files.push_back("docs/" + e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<Example> all_examples() {
  std::vector<Example> all;
  for (const auto& f : doc_files())
    for (auto& e : read_examples(f)) all.push_back(e);
  return all;
}

std::string test_name(const testing::TestParamInfo<Example>& info) {
  std::string s = fs::path(info.param.file).filename().string() + "_" + std::to_string(info.param.ordinal);
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class DocExample : public testing::TestWithParam<Example> {};

}  // namespace

TEST_P(DocExample, RunsAndExitsZero) {
  const Example& ex = GetParam();
  // Never the real multicast transport outside the netns wrapper (docs/CONSOLE.md).
  ASSERT_EQ(ex.code.find("udpm://"), std::string::npos) << ex.file << ":" << ex.line << " uses udpm://";
  const fs::path dir = fs::temp_directory_path() / ("s2c_doc_" + test_name({ex, 0}));
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  fs::create_symlink(S2C_EXE, dir / "bin" / "s2c");
  fs::create_symlink(fs::path(S2C_SOURCE_DIR) / "assets", dir / "assets");
  const fs::path script = dir / "example.sh";
  std::ofstream(script) << ex.code;
  const std::string cmd = "cd " + quote(dir.string()) + " && PATH=" + quote((dir / "bin").string()) +
                          ":\"$PATH\" timeout 60 bash -e -o pipefail example.sh 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  EXPECT_EQ(code, 0) << ex.file << ":" << ex.line << (code == 124 ? " (over 60 s)" : "") << "\n"
                     << ex.code << "--- output:\n"
                     << out;
  if (code == 0) fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Docs, DocExample, testing::ValuesIn(all_examples()), test_name);

TEST(DocExamples, ConsoleAndUiHaveRunnableExamples) {
  // The quick examples of these two must stay tagged (the issue that made
  // this test: docs/CONSOLE.md's first example had stopped working).
  for (const char* f : {"docs/CONSOLE.md", "docs/UI.md", "docs/CHECKPOINTS.md"})
    EXPECT_FALSE(read_examples(f).empty()) << f << " has no ```sh runnable block";
}

TEST(DocExamples, TagIsRecognizedOnlyOnShellFences) {
  EXPECT_TRUE(runnable_fence("```sh runnable"));
  EXPECT_TRUE(runnable_fence("```bash runnable"));
  EXPECT_FALSE(runnable_fence("```sh"));
  EXPECT_FALSE(runnable_fence("```"));
  EXPECT_FALSE(runnable_fence("```python runnable"));
}
