// Recorded motion: interpolation, the presence interval (distances, checker), prediction from the
// samples shown so far, and the loader's errors for bad tracks.

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneLoader.h"
#include "posh/scene/Track.h"

namespace posh::scene {
namespace {

std::string trackScene(const std::string& motion) {
  return "name: tracked\n"                                              // 1
         "workspace: {dimension: 2, lower: [0, 0], upper: [20, 20]}\n"  // 2
         "robot: {radius: 0.5, max_speed: 2.0}\n"                       // 3
         "start: [1, 1]\n"                                              // 4
         "goal: [19, 19]\n"                                             // 5
         "horizon: {duration: 10, dt: 0.5}\n"                           // 6
         "obstacles:\n"                                                 // 7
         "  - name: walker\n"                                           // 8
         "    shape: circle\n"                                          // 9
         "    radius: 0.3\n"                                            // 10
         "    center: [2, 10]\n"                                        // 11
         "    motion:\n"                                                // 12
         "      type: track\n" +                                        // 13
         motion;                                                        // 14..
}

const std::string kWalk =
    "      times: [1.0, 2.0, 4.0]\n"                // 14
    "      points: [[2, 10], [3, 10], [3, 12]]\n";  // 15

TEST(Track, InterpolatesAndHoldsOutsideItsSamples) {
  const Scene s = parseScene(trackScene(kWalk));
  const auto shared = std::make_shared<const Scene>(s);
  DynamicScene dyn(shared);
  EXPECT_TRUE(dyn.position(0, 0.0).isApprox(Vec3(2, 10, 0)));
  EXPECT_TRUE(dyn.position(0, 1.5).isApprox(Vec3(2.5, 10, 0)));
  EXPECT_TRUE(dyn.position(0, 3.0).isApprox(Vec3(3, 11, 0)));
  EXPECT_TRUE(dyn.velocity(0, 3.0).isApprox(Vec3(0, 1, 0)));
  EXPECT_TRUE(dyn.position(0, 9.0).isApprox(Vec3(3, 12, 0)));
  EXPECT_TRUE(dyn.velocity(0, 9.0).isZero());
  EXPECT_FALSE(dyn.present(0, 0.5));
  EXPECT_TRUE(dyn.present(0, 1.0));
  EXPECT_TRUE(dyn.present(0, 4.0));
  EXPECT_FALSE(dyn.present(0, 4.01));
  // Round trip.
  const Scene t = parseScene(toYaml(s));
  EXPECT_EQ(t.obstacles[0].motion.times, s.obstacles[0].motion.times);
  EXPECT_EQ(t.obstacles[0].motion.present_from, 1.0);
}

TEST(Track, AbsentObstaclesAreNotSeenByDistancesOrTheChecker) {
  const auto shared = std::make_shared<const Scene>(parseScene(trackScene(kWalk)));
  auto dyn = std::make_shared<DynamicScene>(shared);
  const SceneDistance dist(*dyn);
  const Eigen::Vector3d p(2.0, 10.0, 0.0);  // on the first sample
  std::vector<ObstacleDistance> out;
  dist.distances(p, 1.0, 0.0, out);
  EXPECT_TRUE(out.empty());  // before its first sample
  EXPECT_TRUE(std::isinf(dist.minDistance(p, 0.5)));
  dist.distances(p, 1.0, 1.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, -0.3, 1e-12);
  EXPECT_TRUE(std::isinf(dist.minDistance(Eigen::Vector3d(3, 12, 0), 5.0)));  // gone
  // The OMPL checker follows: the state is valid before the walker appears.
  const auto si = ompl_bridge::makeSpaceInformation(dyn);
  const auto checker =
      std::dynamic_pointer_cast<ompl_bridge::SceneValidityChecker>(si->getStateValidityChecker());
  ASSERT_TRUE(checker);
  EXPECT_TRUE(checker->isValidAt(Vec3(2, 10, 0), 0.5));
  EXPECT_FALSE(checker->isValidAt(Vec3(2, 10, 0), 1.0));
  EXPECT_TRUE(checker->isValidAt(Vec3(3, 12, 0), 4.5));
}

TEST(Track, ExplicitPresenceInterval) {
  const Scene s = parseScene(trackScene(kWalk + "      present: [0, 3]\n"));
  const auto shared = std::make_shared<const Scene>(s);
  DynamicScene dyn(shared);
  EXPECT_TRUE(dyn.present(0, 0.0));
  EXPECT_FALSE(dyn.present(0, 3.5));
  const Scene t = parseScene(toYaml(s));
  EXPECT_EQ(t.obstacles[0].motion.present_until, 3.0);
}

TEST(Track, PredictionUsesOnlyTheSamplesShownSoFar) {
  const auto shared = std::make_shared<const Scene>(parseScene(trackScene(kWalk)));
  DynamicScene dyn(shared);
  // Before any sample: not seen, not predicted.
  EXPECT_FALSE(dyn.predictedPresent(0, 2.0));
  dyn.advance(1.5);  // one sample seen: no velocity yet, stands at it
  EXPECT_TRUE(dyn.predictedPresent(0, 2.0));
  EXPECT_TRUE(dyn.predictedPosition(0, 3.0).isApprox(Vec3(2, 10, 0)));
  dyn.advance(1.0);  // t = 2.5: samples at 1 and 2 seen, moving +x at 1 m/s
  // The true motion turns to +y at t = 2; the prediction cannot know that.
  EXPECT_TRUE(dyn.predictedPosition(0, 3.5).isApprox(Vec3(4.5, 10, 0)));
  EXPECT_TRUE(dyn.position(0, 3.5).isApprox(Vec3(3, 11.5, 0)));
  // Predicted-pose distances follow the prediction and its presence.
  SceneDistanceOptions o;
  o.poses = SceneDistanceOptions::Poses::Predicted;
  const SceneDistance predicted(dyn, o);
  EXPECT_NEAR(predicted.minDistance(Eigen::Vector3d(4.5, 10, 0), 3.5), -0.3, 1e-12);
  dyn.advance(2.0);  // t = 4.5: gone
  EXPECT_FALSE(dyn.predictedPresent(0, 5.0));
  EXPECT_TRUE(std::isinf(predicted.minDistance(Eigen::Vector3d(3, 12, 0), 5.0)));
}

void expectTrackError(const std::string& motion, int line, const std::string& field,
                      const std::string& words) {
  SCOPED_TRACE(field + " / " + words);
  try {
    parseScene(trackScene(motion), "t.yaml");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(Track, BadTracksAreErrors) {
  expectTrackError("      times: [1.0, 3.0, 2.0]\n      points: [[2, 10], [3, 10], [3, 12]]\n", 14,
                   "obstacles[0].motion.times[2]", "increase strictly");
  expectTrackError("      times: [1.0, 1.0]\n      points: [[2, 10], [3, 10]]\n", 14,
                   "obstacles[0].motion.times[1]", "increase strictly");
  expectTrackError("      times: [1.0]\n      points: [[2, 10]]\n", 14, "obstacles[0].motion.times",
                   "at least 2 samples");
  expectTrackError("      times: [1.0, 2.0]\n      points: [[2, 10]]\n", 15,
                   "obstacles[0].motion.points", "1 points for 2 times");
  expectTrackError("      times: [1.0, .nan]\n      points: [[2, 10], [3, 10]]\n", 14,
                   "obstacles[0].motion.times[1]", "non-finite");
  expectTrackError(kWalk + "      present: [3, 1]\n", 16, "obstacles[0].motion.present",
                   "present[0] <= present[1]");
  expectTrackError("      points: [[2, 10], [3, 10]]\n", 12, "obstacles[0].motion.times",
                   "missing required key");
}

TEST(Track, CodeBuiltBadTracksThrowInsteadOfCrashing) {
  Scene s = parseScene(trackScene(kWalk));
  s.obstacles[0].motion.times = {1.0};
  s.obstacles[0].motion.points.resize(1);
  EXPECT_THROW(DynamicScene(std::make_shared<const Scene>(s)), std::invalid_argument);
  EXPECT_THROW(validateScene(s), SceneError);
}

}  // namespace
}  // namespace posh::scene
