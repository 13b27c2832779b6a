// Every section of the design document the code cites (docs/design.md, then a section sign and
// its number) exists. The sources, headers, tests, demos, benchmarks, scripts, CMake files, fuzz
// inputs and configs are scanned, and each cited number must be a numbered heading ("## N.
// Title") of docs/design.md. A citation may list several sections ("§5, §8") and may continue on
// the next comment line.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kSection = "\xC2\xA7";  // "§" in UTF-8

struct Citation {
  std::string file;
  int line = 0;
  std::string section;  // "7", or "3.2" for a subsection
};

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The section numbers of the headings of a Markdown text: "## 7. Title" gives "7", "### 7.2
/// Title" gives "7.2".
std::set<std::string> headingNumbers(const std::string& markdown) {
  std::set<std::string> numbers;
  std::istringstream in(markdown);
  std::string line;
  while (std::getline(in, line)) {
    std::size_t i = 0;
    while (i < line.size() && line[i] == '#') ++i;
    if (i == 0 || i >= line.size() || line[i] != ' ') continue;
    ++i;
    std::size_t j = i;
    while (j < line.size() && (std::isdigit(static_cast<unsigned char>(line[j])) || line[j] == '.'))
      ++j;
    std::string number = line.substr(i, j - i);
    while (!number.empty() && number.back() == '.') number.pop_back();
    if (!number.empty() && std::isdigit(static_cast<unsigned char>(number[0])))
      numbers.insert(number);
  }
  return numbers;
}

/// Skips blanks and, after a line break, the next line's comment leader (// /// # * --).
std::size_t skipBlanks(const std::string& text, std::size_t i) {
  while (i < text.size()) {
    const char c = text[i];
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
    } else if (c == '\n') {
      ++i;
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      while (i < text.size() && (text[i] == '/' || text[i] == '#' || text[i] == '*' ||
                                 text[i] == '-' || text[i] == ';'))
        ++i;
    } else {
      break;
    }
  }
  return i;
}

/// Every citation of a text (the file name, a section sign and a number, then optionally more
/// section signs and numbers separated by commas or "and"), with its line.
std::vector<Citation> citations(const std::string& file, const std::string& text) {
  std::vector<Citation> out;
  const std::string key = "design.md";
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    std::size_t i = skipBlanks(text, at + key.size());
    while (text.compare(i, kSection.size(), kSection) == 0) {
      i += kSection.size();
      std::size_t j = i;
      while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) ||
                                 (text[j] == '.' && j + 1 < text.size() &&
                                  std::isdigit(static_cast<unsigned char>(text[j + 1])))))
        ++j;
      Citation c;
      c.file = file;
      c.line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + i, '\n'));
      c.section = text.substr(i, j - i);
      out.push_back(c);
      // A list: "§5, §8" or "§5 and §8".
      i = skipBlanks(text, j);
      if (i < text.size() && text[i] == ',') {
        i = skipBlanks(text, i + 1);
      } else if (text.compare(i, 4, "and ") == 0) {
        i = skipBlanks(text, i + 4);
      }
    }
  }
  return out;
}

std::vector<Citation> citationsInTree() {
  const fs::path root(POSH_SOURCE_DIR);
  std::vector<Citation> all;
  for (const char* folder :
       {"src", "include", "tests", "demos", "perf", "scripts", "cmake", "fuzz", "config"}) {
    if (!fs::is_directory(root / folder)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / folder)) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      static const std::set<std::string> kText = {".h",   ".hpp", ".cpp", ".cc",   ".cmake",
                                                  ".in",  ".sh",  ".py",  ".yaml", ".yml",
                                                  ".txt", ".md",  ".supp"};
      if (!kText.count(ext)) continue;
      const auto found =
          citations(fs::relative(entry.path(), root).string(), readFile(entry.path()));
      all.insert(all.end(), found.begin(), found.end());
    }
  }
  const auto top = citations("CMakeLists.txt", readFile(root / "CMakeLists.txt"));
  all.insert(all.end(), top.begin(), top.end());
  return all;
}

TEST(DesignReferences, TheScannerFindsListsAndContinuedLines) {
  // Built from pieces so that this file holds no citation of its own.
  const std::string d = std::string("docs/design") + ".md ";
  const std::string text = "// see " + d + kSection + "5, " + kSection + "8.\n// and " + d +
                           "\n// " + kSection + "12 there; " + d + kSection + "3.2 too\n" + d +
                           "without a section";
  const auto found = citations("x.h", text);
  ASSERT_EQ(found.size(), 4u);
  EXPECT_EQ(found[0].section, "5");
  EXPECT_EQ(found[0].line, 1);
  EXPECT_EQ(found[1].section, "8");
  EXPECT_EQ(found[2].section, "12");
  EXPECT_EQ(found[2].line, 3);
  EXPECT_EQ(found[3].section, "3.2");

  const auto numbers =
      headingNumbers("# Title\n## 1. One\ntext 2. no\n## 12. Twelve\n### 12.3 Sub\n");
  EXPECT_EQ(numbers, (std::set<std::string>{"1", "12", "12.3"}));
}

TEST(DesignReferences, EveryCitedSectionExists) {
  const std::set<std::string> sections =
      headingNumbers(readFile(fs::path(POSH_SOURCE_DIR) / "docs" / "design.md"));
  ASSERT_GE(sections.size(), 10u) << "docs/design.md has lost its numbered headings";
  const std::vector<Citation> all = citationsInTree();
  // The code cites the design in dozens of places; far fewer means the scan broke.
  EXPECT_GE(all.size(), 30u);
  for (const Citation& c : all) {
    EXPECT_TRUE(sections.count(c.section))
        << c.file << ":" << c.line << " cites docs/design.md " << kSection << c.section
        << ", which has no such section heading";
  }
}

}  // namespace
