// SceneDistance timing: ns per distances() query of one robot sphere at the planning cut-off
// (robot radius + 1 m), at random points of the workspace, by a scan of every obstacle (brute),
// the FCL AABB tree (broadphase) or our cell grid (grid),
// with our exact narrowphase and with FCL's closed forms; on every scenes/forest_*.yaml that
// exists (and the other scenes/*.yaml), a synthetic 25-obstacle 50 m forest and a 200-obstacle 150
// m forest. Variants:
//   static  - every query at t = 0 (obstacle poses cached),
//   moving  - the query time cycles through the 60 layer times of a 30 s horizon, so every query
//             re-places the moving obstacles and refits the tree (the worst case for predicted
//             poses, where each factor layer has its own time); moving/broadphase_refit
//             refits the tree after every move (broadphase_refresh_after = 0).
// Plus per-shape point-to-obstacle costs (one obstacle, no broadphase).
//
// Run: build/perf_distance [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "posh/scene/ForestGenerator.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneLoader.h"

namespace {

using namespace posh::scene;

struct Fixture {
  std::shared_ptr<const Scene> scene;
  std::unique_ptr<DynamicScene> dynamic;
  std::vector<Eigen::Vector3d> points;  // random query points in the workspace [m]
};

std::shared_ptr<Fixture> makeFixture(Scene scene) {
  auto f = std::make_shared<Fixture>();
  f->scene = std::make_shared<const Scene>(std::move(scene));
  f->dynamic = std::make_unique<DynamicScene>(f->scene);
  std::mt19937_64 rng(42);
  const Workspace& ws = f->scene->workspace;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 4096; ++i) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = ws.lower[k] + u(rng) * (ws.upper[k] - ws.lower[k]);
    if (f->scene->dimension() == 2) p.z() = 0.0;
    f->points.push_back(p);
  }
  return f;
}

void benchDistances(benchmark::State& state, std::shared_ptr<Fixture> f, SceneDistanceOptions o,
                    bool moving) {
  const SceneDistance sd(*f->dynamic, o);
  const double cutoff = f->scene->robot.radius + 1.0;
  const double dt = f->scene->horizon.dt;
  std::vector<ObstacleDistance> out;
  out.reserve(f->scene->obstacles.size());
  std::size_t i = 0, hits = 0, layer = 0;
  for (auto _ : state) {
    const double t = moving ? dt * static_cast<double>(layer++ % 60) : 0.0;
    sd.distances(f->points[i++ & 4095], cutoff, t, out);
    hits += out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["obstacles"] = static_cast<double>(f->scene->obstacles.size());
  state.counters["moving"] =
      static_cast<double>(std::count_if(f->scene->obstacles.begin(), f->scene->obstacles.end(),
                                        [](const Obstacle& o) { return o.isMoving(); }));
  state.counters["hits/query"] =
      benchmark::Counter(static_cast<double>(hits), benchmark::Counter::kAvgIterations);
}

void benchMinDistance(benchmark::State& state, std::shared_ptr<Fixture> f, SceneDistanceOptions o) {
  const SceneDistance sd(*f->dynamic, o);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(sd.minDistance(f->points[i++ & 4095], 0.0));
}

void registerScene(const std::string& name, const std::shared_ptr<Fixture>& f) {
  for (const bool moving : {false, true}) {
    for (const int mode : {0, 1, 2}) {  // brute, AABB tree, grid
      for (const auto np : {SceneDistanceOptions::Narrowphase::Exact,
                            SceneDistanceOptions::Narrowphase::FclClosedForm}) {
        SceneDistanceOptions o;
        o.use_broadphase = mode == 1;
        o.broadphase_min_obstacles = 0;  // measure the tree itself, whatever the obstacle count
        o.use_grid = mode == 2;
        o.grid_min_obstacles = 0;
        o.narrowphase = np;
        const char* mode_name[] = {"/brute", "/broadphase", "/grid"};
        const std::string label =
            "distances/" + name + (moving ? "/moving" : "/static") + mode_name[mode] +
            (np == SceneDistanceOptions::Narrowphase::Exact ? "/exact" : "/fcl");
        benchmark::RegisterBenchmark(label.c_str(), benchDistances, f, o, moving);
      }
    }
  }
  // The tree refitted after every move (broadphase_refresh_after = 0): minus
  // moving/brute/exact, the cost of the refit the default refresh delay avoids.
  SceneDistanceOptions refit;
  refit.broadphase_min_obstacles = 0;
  refit.use_grid = false;
  refit.broadphase_refresh_after = 0;
  benchmark::RegisterBenchmark(("distances/" + name + "/moving/broadphase_refit/exact").c_str(),
                               benchDistances, f, refit, true);
  for (const bool broadphase : {true, false}) {
    SceneDistanceOptions o;
    o.use_broadphase = broadphase;
    o.broadphase_min_obstacles = 0;
    o.use_grid = false;
    benchmark::RegisterBenchmark(
        ("minDistance/" + name + (broadphase ? "/broadphase" : "/brute")).c_str(), benchMinDistance,
        f, o);
  }
}

/// One obstacle of each kind, robot points around it (about half of them inside): the cost of
/// the point-to-shape routine itself.
void registerShapes() {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  for (const ShapeKind kind :
       {ShapeKind::Circle, ShapeKind::Box2D, ShapeKind::Polygon, ShapeKind::Sphere,
        ShapeKind::Box3D, ShapeKind::Cylinder, ShapeKind::Capsule}) {
    const bool planar =
        kind == ShapeKind::Circle || kind == ShapeKind::Box2D || kind == ShapeKind::Polygon;
    Scene s;
    s.name = "shape";
    s.workspace.dimension = planar ? 2 : 3;
    s.workspace.lower = Eigen::Vector3d(-3, -3, planar ? 0 : -3);
    s.workspace.upper = Eigen::Vector3d(3, 3, planar ? 0 : 3);
    Obstacle o;
    o.name = "o";
    o.shape.kind = kind;
    o.shape.radius = 1.5;
    o.shape.length = 2.0;
    o.shape.size = Eigen::Vector3d(3.0, 2.0, planar ? 0.0 : 2.5);
    if (kind == ShapeKind::Polygon) {
      for (int k = 0; k < 6; ++k) {  // hexagon
        const double a = k * M_PI / 3.0;
        o.shape.vertices.emplace_back(2.0 * std::cos(a), 2.0 * std::sin(a));
      }
    } else {
      o.rotation = planar ? Eigen::Matrix3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())) : R;
    }
    s.obstacles.push_back(o);
    auto f = makeFixture(std::move(s));
    for (const auto np : {SceneDistanceOptions::Narrowphase::Exact,
                          SceneDistanceOptions::Narrowphase::FclClosedForm}) {
      SceneDistanceOptions opt;
      opt.use_broadphase = false;
      opt.narrowphase = np;
      benchmark::RegisterBenchmark(
          (std::string("shape/") +
           (kind == ShapeKind::Box2D   ? "box2d"
            : kind == ShapeKind::Box3D ? "box3d"
                                       : toString(kind)) +
           (np == SceneDistanceOptions::Narrowphase::Exact ? "/exact" : "/fcl"))
              .c_str(),
          benchMinDistance, f, opt);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  const fs::path dir = fs::path(POSH_SOURCE_DIR) / "scenes";
  if (fs::is_directory(dir)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      // The forests, and the hand-made scenes for comparison (narrow passage, 3D pillars).
      if (entry.path().extension() == ".yaml") {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    try {
      registerScene(file.stem().string(), makeFixture(loadScene(file.string())));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "skipping %s: %s\n", file.c_str(), e.what());
    }
  }
  ForestOptions forest25;
  forest25.seed = 101;
  forest25.obstacles = 25;
  registerScene("synthetic_forest_25", makeFixture(generateForest(forest25)));
  ForestOptions forest200;
  forest200.seed = 102;
  forest200.obstacles = 200;
  forest200.size = 150.0;
  registerScene("synthetic_forest_200", makeFixture(generateForest(forest200)));
  registerShapes();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
