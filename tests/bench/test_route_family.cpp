// The route family (posh scene route, --family route): long worlds that must stay solvable, be
// deterministic in the seed and be about as long as asked.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "posh/bench/Limit.h"
#include "posh/scene/RouteGenerator.h"
#include "posh/scene/SceneFamilies.h"
#include "posh/scene/SceneLoader.h"

using posh::scene::generateRoute;

TEST(RouteFamily, IsAboutAsLongAsAskedAndDeterministic) {
  for (const double length : {20.0, 50.0, 500.0}) {
    SCOPED_TRACE(length);
    const auto a = generateRoute(7, length);
    const auto b = generateRoute(7, length);
    EXPECT_EQ(posh::scene::toYaml(a), posh::scene::toYaml(b));
    const double distance = (a.goal - a.start).norm();
    // The route's ends are `length` apart in x; the band is 30 m wide.
    EXPECT_GE(distance, length);
    EXPECT_LE(distance, std::hypot(length, 14.0));
    // The scene's horizon leaves room at 0.75 m/s, half the robot's top speed.
    EXPECT_NEAR(a.horizon.duration * a.robot.max_speed / 2.0, length, 0.5);
    int moving = 0;
    for (const auto& o : a.obstacles) moving += o.motion.kind != posh::scene::MotionKind::Static;
    EXPECT_GE(moving, static_cast<int>(length / 12.0) - 2) << "people along the route";
  }
  EXPECT_NE(posh::scene::toYaml(generateRoute(1, 50.0)),
            posh::scene::toYaml(generateRoute(2, 50.0)));
  EXPECT_THROW(generateRoute(0, 5.0), std::invalid_argument);
  EXPECT_THROW(generateRoute(0, 1e9), std::invalid_argument);
  EXPECT_THROW(generateRoute(0, std::nan("")), std::invalid_argument);
}

// A robot that knows the people's true motion can cross every generated route: the corridor is
// free of trees and the people can be passed (the space-time limit, bench/Limit.h).
TEST(RouteFamily, EveryRouteIsSolvableWithFullKnowledge) {
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    SCOPED_TRACE(seed);
    auto scene =
        std::make_shared<const posh::scene::Scene>(posh::scene::generateFamilyScene("route", seed));
    const posh::bench::LimitOutcome limit = posh::bench::computeLimit(scene, 0, 10);
    EXPECT_TRUE(limit.feasible);
    EXPECT_LE(limit.time_to_goal, scene->horizon.duration);
  }
}
