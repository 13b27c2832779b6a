#pragma once
// A minimal SVG writer in world coordinates (metres): y points up in the world and down in SVG,
// so the canvas flips it. Self-contained output, no external resources.

#include <Eigen/Core>
#include <sstream>
#include <string>
#include <vector>

namespace posh::viz {

class SvgCanvas {
 public:
  /// Maps the world rectangle [lower, upper] (metres) to an image `width_px` wide, keeping the
  /// aspect ratio, with a margin in pixels.
  SvgCanvas(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper, double width_px = 800.0,
            double margin_px = 20.0);

  /// `style` is raw SVG attributes, e.g. `fill="#888" stroke="none"`.
  void rect(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper, const std::string& style);
  void circle(const Eigen::Vector2d& center, double radius, const std::string& style);
  void polygon(const std::vector<Eigen::Vector2d>& points, const std::string& style);
  void polyline(const std::vector<Eigen::Vector2d>& points, const std::string& style);
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& style);
  /// Text anchored at a world point; `size_px` is the font size in pixels.
  void text(const Eigen::Vector2d& at, const std::string& text, double size_px = 14.0,
            const std::string& style = "fill=\"#222\"");
  /// Appends raw SVG markup (e.g. a <g> with animation elements).
  void raw(const std::string& markup) { body_ << markup; }

  /// World -> pixel.
  Eigen::Vector2d toPixel(const Eigen::Vector2d& p) const;
  double toPixels(double metres) const { return metres * scale_; }
  double width() const { return width_; }
  double height() const { return height_; }

  /// The complete document.
  std::string str() const;
  /// Writes str() to a file; throws std::runtime_error if it cannot.
  void save(const std::string& path) const;

 private:
  std::string points(const std::vector<Eigen::Vector2d>& pts) const;
  Eigen::Vector2d lower_, upper_;
  double scale_, margin_, width_, height_;
  std::ostringstream body_;
};

/// Escapes &, <, >, " for SVG text and attributes.
std::string escapeXml(const std::string& s);

}  // namespace posh::viz
