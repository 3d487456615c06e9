// The force knowledge sources on the simulated cell, through the blackboard, against the
// scenes' ground truth.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "drivers/sim/scene.h"
#include "geometry/angles.h"
#include "knowledge_sources/force/probe.h"
#include "knowledge_sources/force/sources.h"
#include "support/sim_cell.h"

namespace aex::knowledge_sources::force {
namespace {

using namespace aex::blackboard;
using aex::testing::SimCell;
using geometry::Box3;
using geometry::Plane;
using geometry::Vec3;

struct Sources : aex::testing::SourceList {
  Sources() : SourceList(AddForceSources) {}
};

// Object `i` of the scene as the laser's coarse scans would have left it: its position at the
// top's height over the box's centre, and its 3-D box.
EntityId PostScannedObject(SimCell& cell, int i) {
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[i]);
  const Box3 b = truth.polyhedron.Bounds();
  return cell.PostObject(truth.id, Vec3(b.Center().x(), b.Center().y(), b.max().z()), b);
}

TEST(ComplianceTest, TheFoamsOfScene5GiveTheirStiffnessAndARigidBlockABound) {
  auto cell = SimCell::FromSceneFile("experiment-5.json");
  Sources ks;
  for (int i = 0; i < 2; ++i) {
    const EntityId o = PostScannedObject(*cell, i);
    const SimCell::Outcome r = cell->RunOn(ks["force.compliance"], o);
    ASSERT_FALSE(r.failed) << r.reason;
    EXPECT_GT(r.robot_time_s, 1.0);
    const double k = std::get<double>(cell->snapshot()->Current(o, "object.compliance")->value);
    const double truth = cell->scene.objects[i].stiffness_n_per_m;
    // The wrist's scale factors are not calibrated: a few per cent.
    EXPECT_NEAR(k, truth, 0.05 * truth) << cell->scene.objects[i].id;
    std::printf("%s: stiffness %.0f N/m (true %.0f)\n", cell->scene.objects[i].id.c_str(), k,
                truth);
    const std::vector<EntityId> left = ks["force.compliance"].Targets(*cell->snapshot());
    EXPECT_EQ(std::count(left.begin(), left.end(), o), 0);  // measured: no target any more
  }
  auto rigid = SimCell::FromSceneFile("experiment-1.json");
  const EntityId block = PostScannedObject(*rigid, 0);
  const SimCell::Outcome r = rigid->RunOn(ks["force.compliance"], block);
  ASSERT_FALSE(r.failed) << r.reason;
  // No measurable give: the bound is far above the integration's 20,000 N/m compliant limit.
  EXPECT_GT(std::get<double>(rigid->snapshot()->Current(block, "object.compliance")->value), 1e5);
  // The tool is lifted clear of the block's top, so that the next motion is no collision.
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(rigid->scene.objects[0]);
  EXPECT_GT(rigid->arm->CurrentPose().translation().z(),
            truth.polyhedron.Bounds().max().z() + 0.01);
}

TEST(ForceSurfaceNormalTest, FourTouchesOnTheTopsOfScene6) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  for (int i : {0, 1, 2}) {  // the two blocks and the foam
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[i]);
    const EntityId o = PostScannedObject(*cell, i);
    const SimCell::Outcome r = cell->RunOn(ks["force.surface_normal"], o);
    ASSERT_FALSE(r.failed) << truth.id << ": " << r.reason;
    Snapshot s = cell->snapshot();
    const std::vector<EntityId> surfaces = s->Children(o, EntityKind::kSurface);
    ASSERT_EQ(surfaces.size(), 1u);
    const Plane p = std::get<Plane>(s->Current(surfaces[0], "surface.plane")->value);
    const Plane top = *Plane::Create(Vec3::UnitZ(), truth.polyhedron.Bounds().max().z());
    const double angle = geometry::Degrees(p.AngleTo(top));
    const double offset =
        std::abs(top.SignedDistance(p.Project(Vec3(truth.centroid.x(), truth.centroid.y(), 0))));
    EXPECT_LT(angle, 1.5) << truth.id;
    EXPECT_LT(offset, 0.0005) << truth.id;  // the foam gives 0.13 mm under the light touch
    std::printf("%s: top from four touches %.2f deg, %.2f mm from the truth\n", truth.id.c_str(),
                angle, offset * 1000);
    const std::vector<EntityId> left = ks["force.surface_normal"].Targets(*s);
    EXPECT_EQ(std::count(left.begin(), left.end(), o), 0);
  }
}

TEST(ForceFailuresTest, EachBadCaseIsAFailedOutcomeWithAReasonAndNoDescriptors) {
  auto cell = SimCell::FromSceneFile("experiment-1.json");
  Sources ks;
  const EntityId o = PostScannedObject(*cell, 0);
  for (const auto& k : ks.list) {
    Devices none = cell->devices;
    none.force = nullptr;
    ActionId a = *cell->bb->BeginAction({cell->session, k->spec().name, "force", o});
    ActionBatch batch;
    k->Run(o, *cell->snapshot(), none, &batch);
    EXPECT_TRUE(batch.failed());
    EXPECT_EQ(batch.reason(), "sensor failed: no wrist force sensor in this cell");
    EXPECT_TRUE(batch.posts().empty());
    ASSERT_TRUE(cell->bb->Commit(a, std::move(batch)).ok());
  }
  // Nothing where the box says: no contact.
  ActionId a = *cell->bb->BeginAction({cell->session, "operator.objects", "none", cell->workspace});
  ActionBatch batch;
  EntityRef ghost = batch.NewEntity(EntityKind::kObject, cell->workspace, "ghost");
  batch.PostDescriptor(ghost, "object.position", Vec3(0.27, 0.27, 0.02));
  batch.PostDescriptor(ghost, "object.bbox", Box3(Vec3(0.26, 0.26, 0), Vec3(0.28, 0.28, 0.02)));
  EntityRef away = batch.NewEntity(EntityKind::kObject, cell->workspace, "away");
  batch.PostDescriptor(away, "object.position", Vec3(1.5, 0.1, 0.02));
  batch.PostDescriptor(away, "object.bbox", Box3(Vec3(1.49, 0.09, 0), Vec3(1.51, 0.11, 0.02)));
  const auto ids = cell->bb->Commit(a, std::move(batch))->entities;
  for (const char* name : {"force.compliance", "force.surface_normal"}) {
    const SimCell::Outcome nothing = cell->RunOn(ks[name], ids[0]);
    EXPECT_TRUE(nothing.failed) << name;
    EXPECT_EQ(nothing.reason.rfind("no contact: nothing under the tool above the table at (0.2", 0),
              0u)
        << nothing.reason;
    EXPECT_EQ(nothing.descriptors, 0u);
    const SimCell::Outcome far = cell->RunOn(ks[name], ids[1]);
    EXPECT_TRUE(far.failed) << name;
    EXPECT_EQ(far.reason.rfind("unreachable: ", 0), 0u) << far.reason;
  }
}

// A calibration posted on the workspace as force.calibration would post it.
void PostCalibration(SimCell& cell, const std::string& date, double residual_deg) {
  ForceCalibration c;
  c.scale = Vec3(1.02, 0.95, 1);
  c.friction_mu = 0.3;
  c.residual_rad = geometry::Radians(residual_deg);
  c.samples = 30;
  nlohmann::json j = CalibrationJson(c);
  j["date"] = date;
  const ActionId a =
      *cell.bb->BeginAction({cell.session, "force.calibration", "force", cell.workspace});
  ActionBatch batch;
  batch.PostDescriptor(cell.workspace, "workspace.force_calibration", JsonText{j.dump()},
                       PostOptions::WithStatus(DescriptorStatus::kVerified));
  ASSERT_TRUE(cell.bb->Commit(a, std::move(batch)).ok());
}

TEST(ForceCalibrationStateTest, TheWristsNormalsAreRatedByTheCalibrationWhileItIsInDate) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  const KnowledgeSource& normal = ks["force.surface_normal"];
  // None: the rules' figure stands, and why.
  std::optional<KnowledgeSource::ExpectedError> e =
      normal.Expected(*cell->snapshot(), "surface.plane");
  ASSERT_TRUE(e.has_value());
  EXPECT_FALSE(e->error.has_value());
  EXPECT_NE(e->why.find("uncalibrated: no force calibration"), std::string::npos) << e->why;
  EXPECT_FALSE(normal.Expected(*cell->snapshot(), "surface.points").has_value());

  // In date: touches and pushes together, better than either.
  const double now = NowS();
  PostCalibration(*cell, IsoDate(now - 86400), 0.2);
  e = normal.Expected(*cell->snapshot(), "surface.plane");
  ASSERT_TRUE(e.has_value() && e->error.has_value());
  EXPECT_LT(*e->error, geometry::Radians(0.2));
  EXPECT_NE(e->why.find("calibrated " + IsoDate(now - 86400)), std::string::npos) << e->why;
  EXPECT_TRUE(ks["force.calibration"].Targets(*cell->snapshot()).empty());
  // A month on it is stale.
  const StoredCalibration later = ReadCalibration(*cell->snapshot(), now + 30 * 86400);
  EXPECT_EQ(later.state, StoredCalibration::State::kStale);
  EXPECT_NE(later.why.find("31 days old, beyond the 30 days"), std::string::npos) << later.why;

  // A stale one: the rules' figure again, said why.
  PostCalibration(*cell, "2025-06-01T00:00:00Z", 0.2);
  e = normal.Expected(*cell->snapshot(), "surface.plane");
  ASSERT_TRUE(e.has_value());
  EXPECT_FALSE(e->error.has_value());
  EXPECT_NE(e->why.find("stale: the force calibration of 2025-06-01T00:00:00Z"), std::string::npos)
      << e->why;
}

}  // namespace
}  // namespace aex::knowledge_sources::force
