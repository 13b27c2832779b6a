#include "posh/homotopy/HSignature.h"

#include <algorithm>
#include <sstream>

namespace posh::homotopy {

void appendReduced(Word& word, Letter letter) {
  if (!word.empty() && word.back().obstacle == letter.obstacle &&
      word.back().direction == -letter.direction) {
    word.pop_back();
  } else {
    word.push_back(letter);
  }
}

Word reduce(const Word& word) {
  // Appending one letter at a time with cancellation against the top is a free-group
  // reduction: the result has no adjacent inverse pair.
  Word out;
  out.reserve(word.size());
  for (const Letter& l : word) appendReduced(out, l);
  return out;
}

void segmentLetters(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const std::vector<Eigen::Vector2d>& centres, Word& out) {
  struct Hit {
    double s;  // fraction along the segment
    Letter letter;
  };
  std::vector<Hit> hits;
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const Eigen::Vector2d& c = centres[k];
    // Half-open sides: "right" means x >= c_x, so a path that touches the line and returns
    // crosses twice or not at all, never once.
    const bool a_right = a.x() >= c.x();
    const bool b_right = b.x() >= c.x();
    if (a_right == b_right) continue;
    const double s = (c.x() - a.x()) / (b.x() - a.x());
    const double y = a.y() + s * (b.y() - a.y());
    if (y <= c.y()) continue;  // below the obstacle: not its ray
    hits.push_back({s, {static_cast<int>(k), a_right ? -1 : +1}});
  }
  std::sort(hits.begin(), hits.end(), [](const Hit& p, const Hit& q) {
    return p.s < q.s || (p.s == q.s && p.letter.obstacle < q.letter.obstacle);
  });
  for (const Hit& h : hits) appendReduced(out, h.letter);
}

Word signature(const std::vector<Eigen::Vector2d>& path,
               const std::vector<Eigen::Vector2d>& centres) {
  Word word;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    segmentLetters(path[i], path[i + 1], centres, word);
  }
  return word;
}

std::string toString(const Word& word) {
  if (word.empty()) return "e";
  std::ostringstream os;
  for (std::size_t i = 0; i < word.size(); ++i) {
    if (i) os << ' ';
    os << 't' << word[i].obstacle << (word[i].direction < 0 ? "'" : "");
  }
  return os.str();
}

}  // namespace posh::homotopy
