#pragma once
/// @file
/// H-signatures of 2D paths as the POSH paper uses them (docs/design.md §6): from each obstacle
/// centre a ray goes up (+y); walking the path, crossing obstacle k's ray left-to-right appends
/// t_k, right-to-left appends t̄_k; adjacent t_k t̄_k / t̄_k t_k pairs cancel. Equal reduced
/// words <=> same homotopy class (fixed endpoints). A word form, so it does not collapse
/// numerically with many obstacles (unlike the complex-number H-signature).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace posh::homotopy {

/// One letter: obstacle index and direction (+1 = t_k left-to-right, -1 = t̄_k).
struct Letter {
  int obstacle = 0;
  int direction = 1;
  bool operator==(const Letter& o) const {
    return obstacle == o.obstacle && direction == o.direction;
  }
};

using Word = std::vector<Letter>;

/// Appends a letter, cancelling it against the last one when they are inverse (so the word
/// stays reduced).
void appendReduced(Word& word, Letter letter);

/// Fully reduces any word (repeatedly removes adjacent inverse pairs).
Word reduce(const Word& word);

/// The letters a segment a -> b contributes for rays cast up from `centres` (x, y), in the
/// order the segment crosses them. A ray is crossed when the segment passes strictly through
/// the vertical line x = c_x at a height above c_y; touching the line counts once (half-open
/// rule: an endpoint exactly on the line belongs to the side x >= c_x).
void segmentLetters(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const std::vector<Eigen::Vector2d>& centres, Word& out);

/// Reduced h-signature of a polyline path.
Word signature(const std::vector<Eigen::Vector2d>& path,
               const std::vector<Eigen::Vector2d>& centres);

/// Human-readable word, e.g. "t3 t1' t7" (t̄ written as t'); "e" for the empty word.
std::string toString(const Word& word);

}  // namespace posh::homotopy
