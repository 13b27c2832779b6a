#pragma once
// Helpers for the map and track tests: a scratch folder with files written from strings.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace posh::maps_test {

// A fresh folder under the system temp dir, removed with the object.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            ("posh_maps_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream out(file(name), std::ios::binary);
    out << bytes;
    return file(name);
  }

 private:
  std::filesystem::path path_;
};

// A binary PGM from rows of characters: '#' occupied (0), '.' free (254), '?' unknown (205).
inline std::string pgmFromRows(const std::vector<std::string>& rows) {
  std::string out =
      "P5\n" + std::to_string(rows[0].size()) + " " + std::to_string(rows.size()) + "\n255\n";
  for (const auto& r : rows)
    for (const char c : r) out += static_cast<char>(c == '#' ? 0 : c == '?' ? 205 : 254);
  return out;
}

}  // namespace posh::maps_test
