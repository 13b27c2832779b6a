#pragma once
// The three kinds of validity checker an OMPL app hands the graph planners, each on its own
// 2D environment: POSH's scene checker (a committed scene), a checker with analytic clearance
// (circles), and an isValid-only occupancy grid whose extent is not a multiple of its cell nor
// of the planner's field cell. The app-side checkers record every query outside the bounds.

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/scene/SceneLoader.h"

namespace posh::conventions {

namespace ob = ompl::base;

struct Circle {
  double x, y, r;
};

inline double circleClearance(const std::vector<Circle>& circles, double x, double y) {
  double c = 1e300;
  for (const auto& o : circles) c = std::min(c, std::hypot(x - o.x, y - o.y) - o.r);
  return c;
}

/// Clearance-providing checker: signed distance to the nearest circle (EXACT).
class CircleChecker : public ob::StateValidityChecker {
 public:
  CircleChecker(const ob::SpaceInformationPtr& si, std::vector<Circle> circles)
      : ob::StateValidityChecker(si), circles_(std::move(circles)) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ob::State* s) const override {
    return si_->satisfiesBounds(s) && clearance(s) > 0.0;
  }
  double clearance(const ob::State* s) const override {
    if (!si_->satisfiesBounds(s)) ++outside;
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return circleClearance(circles_, v->values[0], v->values[1]);
  }
  mutable std::atomic<int> outside{0};

 private:
  std::vector<Circle> circles_;
};

/// isValid-only occupancy grid, indexed by the state as a map checker does: a query outside
/// the bounds would read past the grid, so it is counted (and answered "invalid") instead.
class GridChecker : public ob::StateValidityChecker {
 public:
  GridChecker(const ob::SpaceInformationPtr& si, double cell, const std::vector<Circle>& circles)
      : ob::StateValidityChecker(si), cell_(cell) {
    const auto& b = si->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
    low_x_ = b.low[0];
    low_y_ = b.low[1];
    nx_ = static_cast<int>(std::floor((b.high[0] - b.low[0]) / cell)) + 1;
    ny_ = static_cast<int>(std::floor((b.high[1] - b.low[1]) / cell)) + 1;
    occupied_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        // A cell is occupied when any part of it is inside a circle: conservative raster.
        const double cx = low_x_ + (i + 0.5) * cell, cy = low_y_ + (j + 0.5) * cell;
        occupied_[static_cast<std::size_t>(j) * nx_ + i] =
            circleClearance(circles, cx, cy) < 0.5 * std::sqrt(2.0) * cell ? 1 : 0;
      }
    }
  }
  bool isValid(const ob::State* s) const override {
    if (!si_->satisfiesBounds(s)) {
      ++outside;
      return false;
    }
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    const int i = static_cast<int>(std::floor((v->values[0] - low_x_) / cell_));
    const int j = static_cast<int>(std::floor((v->values[1] - low_y_) / cell_));
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) {
      ++outside;
      return false;
    }
    return occupied_[static_cast<std::size_t>(j) * nx_ + i] == 0;
  }
  mutable std::atomic<int> outside{0};

 private:
  double cell_, low_x_, low_y_;
  int nx_, ny_;
  std::vector<char> occupied_;
};

enum class CheckerKind { Scene, Clearance, Grid };

inline const char* kindName(CheckerKind k) {
  switch (k) {
    case CheckerKind::Scene:
      return "scene";
    case CheckerKind::Clearance:
      return "clearance";
    case CheckerKind::Grid:
      return "grid";
  }
  return "?";
}

struct Environment {
  CheckerKind kind;
  ob::SpaceInformationPtr si;
  std::shared_ptr<scene::DynamicScene> scene;  // Scene kind only
  /// Queries outside the bounds seen by the app-side checker (0 for the scene checker).
  std::function<int()> outside = [] { return 0; };
  /// Planner parameters this environment needs (the grid's field cell).
  std::vector<std::pair<std::string, std::string>> params;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> queries;  // start, goal
};

inline ob::SpaceInformationPtr boxSpace(double x0, double y0, double x1, double y1) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds b(2);
  b.setLow(0, x0);
  b.setLow(1, y0);
  b.setHigh(0, x1);
  b.setHigh(1, y1);
  space->setBounds(b);
  return std::make_shared<ob::SpaceInformation>(space);
}

/// `runs` start/goal pairs: start in the left fifth, goal in the right fifth of the bounds,
/// both valid with some room, from a fixed seed.
inline void addQueries(Environment& env, int runs, unsigned seed) {
  const auto& b = env.si->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
  std::mt19937 rng(seed);
  ob::ScopedState<> st(env.si);
  auto sample = [&](double f0, double f1) {
    for (;;) {
      std::uniform_real_distribution<double> ux(b.low[0] + f0 * (b.high[0] - b.low[0]),
                                                b.low[0] + f1 * (b.high[0] - b.low[0]));
      std::uniform_real_distribution<double> uy(b.low[1] + 0.1 * (b.high[1] - b.low[1]),
                                                b.high[1] - 0.1 * (b.high[1] - b.low[1]));
      const Eigen::Vector2d p(ux(rng), uy(rng));
      // Valid with a margin: every neighbour 0.6 m away valid too.
      bool ok = true;
      for (int k = 0; k < 9 && ok; ++k) {
        st[0] = p.x() + 0.6 * ((k % 3) - 1);
        st[1] = p.y() + 0.6 * ((k / 3) - 1);
        ok = env.si->satisfiesBounds(st.get()) && env.si->isValid(st.get());
      }
      if (ok) return p;
    }
  };
  for (int r = 0; r < runs; ++r) {
    const Eigen::Vector2d s = sample(0.03, 0.2);
    const Eigen::Vector2d g = sample(0.8, 0.97);
    env.queries.emplace_back(s, g);
  }
}

// Circles of the clearance and grid environments: a field of obstacles between the start and
// goal regions, with gaps wider than the planners' safety distance.
inline std::vector<Circle> circleField() {
  return {{4.0, 3.0, 1.3},  {4.5, 8.0, 1.5},  {7.5, 5.5, 1.6},
          {10.5, 2.5, 1.2}, {10.8, 8.6, 1.4}, {13.0, 5.6, 0.9}};
}

inline Environment makeEnvironment(CheckerKind kind, int runs) {
  Environment env;
  env.kind = kind;
  switch (kind) {
    case CheckerKind::Scene: {
      auto sc = std::make_shared<const scene::Scene>(
          scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/multi_obstacle.yaml"));
      env.scene = std::make_shared<scene::DynamicScene>(sc);
      env.si = ompl_bridge::makeSpaceInformation(env.scene);
      env.queries.emplace_back(sc->start.head<2>(), sc->goal.head<2>());
      addQueries(env, runs - 1, 7);
      break;
    }
    case CheckerKind::Clearance: {
      env.si = boxSpace(0.0, 0.0, 15.7, 11.3);
      auto checker = std::make_shared<CircleChecker>(env.si, circleField());
      env.si->setStateValidityChecker(checker);
      env.si->setup();
      env.outside = [checker] { return checker->outside.load(); };
      addQueries(env, runs, 11);
      break;
    }
    case CheckerKind::Grid: {
      // 15 m x 11.3 m with a 0.45 m map cell and a 0.4 m field cell: neither divides either.
      env.si = boxSpace(0.0, 0.0, 15.0, 11.3);
      auto checker = std::make_shared<GridChecker>(env.si, 0.45, circleField());
      env.si->setStateValidityChecker(checker);
      env.si->setup();
      env.outside = [checker] { return checker->outside.load(); };
      env.params = {{"sdf_resolution", "0.4"}};
      addQueries(env, runs, 13);
      break;
    }
  }
  return env;
}

}  // namespace posh::conventions
