// PGM (portable grey map) reading for occupancy maps: binary P5 (8 and 16 bit) and ASCII P2.
// Every check that bounds memory runs before the pixel buffer is allocated: the pixel count
// against the limit, and the pixel count against what the remaining bytes can hold, so a
// header that lies about the size cannot make the reader allocate more than the file justifies.

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene {

namespace {

class PgmScanner {
 public:
  PgmScanner(const std::string& bytes, const std::string& name) : s_(bytes), name_(name) {}

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw SceneError(name_, line_, field, message);
  }
  [[noreturn]] void failAt(int line, const std::string& field, const std::string& message) const {
    throw SceneError(name_, line, field, message);
  }
  // Binary pixel data has no lines.
  [[noreturn]] void failBinary(const std::string& field, const std::string& message) const {
    throw SceneError(name_, 0, field, message);
  }

  // Skips whitespace and '#' comments (to the end of their line), counting lines.
  void skipSpace() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '#') {
        while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
      } else if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f') {
        ++pos_;
      } else {
        break;
      }
    }
  }

  // A decimal integer of at most 9 digits (so it cannot overflow); false at the end of input.
  bool integer(const std::string& field, long& value) {
    skipSpace();
    if (pos_ >= s_.size()) return false;
    const std::size_t start = pos_;
    value = 0;
    while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') {
      if (pos_ - start >= 9) fail(field, "number too long");
      value = value * 10 + (s_[pos_] - '0');
      ++pos_;
    }
    if (pos_ == start) {
      fail(field, std::string("expected a non-negative integer, got '") +
                      (std::isprint(static_cast<unsigned char>(s_[pos_])) ? s_.substr(pos_, 1)
                                                                          : std::string("?")) +
                      "'");
    }
    if (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_])) &&
        s_[pos_] != '#') {
      fail(field, "expected white space after the number");
    }
    return true;
  }

  long headerInteger(const std::string& field) {
    long v = 0;
    if (!integer(field, v)) fail(field, "truncated header: missing " + field);
    return v;
  }

  std::size_t pos() const { return pos_; }
  void setPos(std::size_t p) { pos_ = p; }
  int line() const { return line_; }
  std::size_t remaining() const { return s_.size() - pos_; }

 private:
  const std::string& s_;
  const std::string& name_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace

PgmImage parsePgm(const std::string& bytes, const std::string& name, std::size_t max_cells) {
  PgmScanner in(bytes, name);
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    in.fail("magic",
            "not a PGM image: expected 'P5' (binary) or 'P2' (ASCII) at the start of the file");
  }
  const bool binary = bytes[1] == '5';
  in.setPos(2);
  if (in.remaining() > 0 && !std::isspace(static_cast<unsigned char>(bytes[2])) &&
      bytes[2] != '#') {
    in.fail("magic", "expected white space after the magic number");
  }
  PgmImage img;
  const long w = in.headerInteger("width");
  const int size_line = in.line();  // of the width, before the scanner moves on
  const long h = in.headerInteger("height");
  const long maxval = in.headerInteger("maxval");
  if (w < 1 || h < 1) in.failAt(size_line, w < 1 ? "width" : "height", "must be at least 1");
  if (w > kMaxMapSide || h > kMaxMapSide) {
    in.failAt(size_line, w > kMaxMapSide ? "width" : "height",
              "image of " + std::to_string(w) + " x " + std::to_string(h) +
                  " pixels has a side over the limit of " + std::to_string(kMaxMapSide));
  }
  const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (count > max_cells) {
    in.failAt(size_line, "width",
              "image of " + std::to_string(w) + " x " + std::to_string(h) + " = " +
                  std::to_string(count) + " pixels is over the limit of " +
                  std::to_string(max_cells));
  }
  if (maxval < 1 || maxval > 65535) in.fail("maxval", "must be in [1, 65535]");
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.maxval = static_cast<int>(maxval);
  if (binary) {
    // Exactly one white-space byte separates maxval from the raster.
    if (in.remaining() == 0) in.failBinary("pixels", "truncated: no pixel data after the header");
    in.setPos(in.pos() + 1);
    const std::size_t per = maxval > 255 ? 2 : 1;
    const std::size_t need = count * per;
    const std::size_t have = in.remaining();
    if (have < need) {
      in.failBinary("pixels", "truncated: the header says " + std::to_string(w) + " x " +
                                  std::to_string(h) + " pixels (" + std::to_string(need) +
                                  " bytes), the file has " + std::to_string(have) +
                                  " bytes of pixel data");
    }
    if (have > need) {
      in.failBinary("pixels", std::to_string(have - need) +
                                  " bytes after the pixel data: the header's size " +
                                  std::to_string(w) + " x " + std::to_string(h) +
                                  " does not match the file");
    }
    img.pixels.resize(count);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + in.pos());
    for (std::size_t k = 0; k < count; ++k) {
      const unsigned v = per == 2 ? (unsigned{p[2 * k]} << 8) | p[2 * k + 1] : unsigned{p[k]};
      if (v > static_cast<unsigned>(maxval)) {
        in.failBinary("pixels", "pixel " + std::to_string(k) + " has value " + std::to_string(v) +
                                    " above maxval " + std::to_string(maxval));
      }
      img.pixels[k] = static_cast<std::uint16_t>(v);
    }
    return img;
  }
  // ASCII: every value takes at least one digit and one separator (the last one none), so more
  // values than that cannot be in the file.
  if (count > in.remaining() / 2 + 1) {
    in.fail("pixels", "truncated: the header says " + std::to_string(count) +
                          " pixels, the file is too short to hold them");
  }
  img.pixels.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    long v = 0;
    if (!in.integer("pixels", v)) {
      in.fail("pixels", "truncated: the header says " + std::to_string(w) + " x " +
                            std::to_string(h) + " = " + std::to_string(count) +
                            " pixels, the file ends after " + std::to_string(k));
    }
    if (v > maxval) {
      in.fail("pixels", "value " + std::to_string(v) + " above maxval " + std::to_string(maxval));
    }
    img.pixels[k] = static_cast<std::uint16_t>(v);
  }
  long extra = 0;
  if (in.integer("pixels", extra)) {
    in.fail("pixels", "more values than the header's " + std::to_string(w) + " x " +
                          std::to_string(h) + " pixels");
  }
  return img;
}

PgmImage readPgm(const std::string& path, std::size_t max_bytes, std::size_t max_cells) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, 0, "image", std::string("cannot open: ") + std::strerror(errno));
  std::string bytes;
  // Read at most one byte past the limit, so a huge file is rejected without reading it all.
  bytes.resize(max_bytes + 1);
  in.read(&bytes[0], static_cast<std::streamsize>(bytes.size()));
  if (in.bad()) throw SceneError(path, 0, "image", "cannot read the file");
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.size() > max_bytes) {
    throw SceneError(path, 0, "image",
                     "file is over the limit of " + std::to_string(max_bytes) + " bytes");
  }
  if (bytes.empty()) throw SceneError(path, 0, "image", "empty file (or a directory)");
  return parsePgm(bytes, path, max_cells);
}

}  // namespace posh::scene
