#include "posh/viz/SvgCanvas.h"

#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace posh::viz {

SvgCanvas::SvgCanvas(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper, double width_px,
                     double margin_px)
    : lower_(lower), upper_(upper), margin_(margin_px) {
  const Eigen::Vector2d extent = (upper - lower).cwiseMax(1e-9);
  scale_ = (width_px - 2.0 * margin_px) / extent.x();
  width_ = width_px;
  height_ = extent.y() * scale_ + 2.0 * margin_px;
  body_ << std::fixed << std::setprecision(2);
}

Eigen::Vector2d SvgCanvas::toPixel(const Eigen::Vector2d& p) const {
  return {margin_ + (p.x() - lower_.x()) * scale_, margin_ + (upper_.y() - p.y()) * scale_};
}

std::string SvgCanvas::points(const std::vector<Eigen::Vector2d>& pts) const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  for (const auto& p : pts) {
    const Eigen::Vector2d q = toPixel(p);
    os << q.x() << ',' << q.y() << ' ';
  }
  return os.str();
}

void SvgCanvas::rect(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
                     const std::string& style) {
  const Eigen::Vector2d a = toPixel({lower.x(), upper.y()});
  body_ << "<rect x=\"" << a.x() << "\" y=\"" << a.y() << "\" width=\""
        << (upper.x() - lower.x()) * scale_ << "\" height=\"" << (upper.y() - lower.y()) * scale_
        << "\" " << style << "/>\n";
}

void SvgCanvas::circle(const Eigen::Vector2d& center, double radius, const std::string& style) {
  const Eigen::Vector2d c = toPixel(center);
  body_ << "<circle cx=\"" << c.x() << "\" cy=\"" << c.y() << "\" r=\"" << radius * scale_ << "\" "
        << style << "/>\n";
}

void SvgCanvas::polygon(const std::vector<Eigen::Vector2d>& pts, const std::string& style) {
  body_ << "<polygon points=\"" << points(pts) << "\" " << style << "/>\n";
}

void SvgCanvas::polyline(const std::vector<Eigen::Vector2d>& pts, const std::string& style) {
  body_ << "<polyline points=\"" << points(pts) << "\" fill=\"none\" " << style << "/>\n";
}

void SvgCanvas::line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& style) {
  const Eigen::Vector2d p = toPixel(a), q = toPixel(b);
  body_ << "<line x1=\"" << p.x() << "\" y1=\"" << p.y() << "\" x2=\"" << q.x() << "\" y2=\""
        << q.y() << "\" " << style << "/>\n";
}

void SvgCanvas::text(const Eigen::Vector2d& at, const std::string& s, double size_px,
                     const std::string& style) {
  const Eigen::Vector2d p = toPixel(at);
  body_ << "<text x=\"" << p.x() << "\" y=\"" << p.y() << "\" font-family=\"sans-serif\" "
        << "font-size=\"" << size_px << "\" " << style << ">" << escapeXml(s) << "</text>\n";
}

std::string SvgCanvas::str() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
     << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_ << "\" height=\"" << height_
     << "\" viewBox=\"0 0 " << width_ << ' ' << height_ << "\">\n"
     << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
     << body_.str() << "</svg>\n";
  return os.str();
}

void SvgCanvas::save(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << str();
  if (!f) throw std::runtime_error("error writing " + path);
}

std::string escapeXml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace posh::viz
