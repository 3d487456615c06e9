#include "knowledge_sources/plugin_loader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "support/sim_cell.h"
#include "support/temp_dir.h"

namespace aex::knowledge_sources {
namespace {

rules::Rulebook Rules() {
  return *rules::Rulebook::LoadDirectory(std::string(AEX_SOURCE_DIR) + "/rules");
}

// The knowledge source of that name among the loaded ones.
KnowledgeSource* Find(const PluginRegistry& registry, const std::string& name) {
  for (const auto& ks : registry.knowledge_sources()) {
    if (ks->spec().name == name) return ks.get();
  }
  return nullptr;
}

TEST(PluginRegistryTest, LoadsTheProjectPlugins) {
  PluginRegistry registry;
  const std::vector<std::string> refused = registry.LoadDirectory(AEX_PLUGIN_DIR, Rules());
  EXPECT_TRUE(refused.empty()) << refused.front();
  ASSERT_EQ(registry.plugins().size(), 4u);  // in file-name order
  EXPECT_EQ(
      registry.plugins()[0].knowledge_sources,
      (std::vector<std::string>{"force.compliance", "force.surface_normal", "force.calibration"}));
  EXPECT_EQ(
      registry.plugins()[1].knowledge_sources,
      (std::vector<std::string>{"range.centroid_height", "range.scan_workspace",
                                "range.segment_image", "range.side_surfaces", "range.surface_count",
                                "range.surface_normal", "range.surface_type", "range.view_faces",
                                "range.verify_surface", "range.verify_adjacent"}));
  EXPECT_EQ(registry.plugins()[2].knowledge_sources,
            (std::vector<std::string>{"tactile.composite_imprint", "tactile.trace_edges",
                                      "tactile.compliance", "tactile.surface_type"}));
  EXPECT_EQ(registry.plugins()[3].knowledge_sources,
            (std::vector<std::string>{"vision.localize_objects", "vision.check_pose"}));
  const Spec& spec = Find(registry, "vision.localize_objects")->spec();
  EXPECT_EQ(spec.sensor, "vision");
  EXPECT_EQ(spec.produces.size(), 4u);
}

// Given the same plugin twice, the second is refused with both plugins named; a built-in
// knowledge source of a name already loaded is refused the same way.
TEST(PluginRegistryTest, ADuplicateKnowledgeSourceNameIsRefusedWithBothPluginsNamed) {
  aex::testing::TempDir dir;
  namespace fs = std::filesystem;
  const std::string d = dir.File("plugins");
  fs::create_directories(d);
  fs::copy_file(std::string(AEX_PLUGIN_DIR) + "/libaex_vision.so", d + "/libaex_vision.so");
  fs::copy_file(std::string(AEX_PLUGIN_DIR) + "/libaex_vision.so", d + "/libaex_vision_copy.so");
  PluginRegistry registry;
  const std::vector<std::string> refused = registry.LoadDirectory(d, Rules());
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(
      refused[0],
      d +
          "/libaex_vision_copy.so: refused: knowledge source 'vision.localize_objects' is already "
          "loaded from " +
          d + "/libaex_vision.so");
  EXPECT_EQ(registry.knowledge_sources().size(), 2u);
  EXPECT_EQ(registry.Find("vision.localize_objects"), Find(registry, "vision.localize_objects"));
  EXPECT_EQ(registry.Find("vision.look"), nullptr);
}

TEST(PluginRegistryTest, RefusesWrongVersionsBadSpecsAndJunkAndLoadsTheRest) {
  aex::testing::TempDir dir;
  namespace fs = std::filesystem;
  const std::string d = dir.File("plugins");
  fs::create_directories(d);
  fs::copy_file(std::string(AEX_PLUGIN_DIR) + "/libaex_vision.so", d + "/libaex_vision.so");
  fs::copy_file(std::string(AEX_TEST_PLUGIN_DIR) + "/libold_version.so", d + "/libold_version.so");
  fs::copy_file(std::string(AEX_TEST_PLUGIN_DIR) + "/libbad_spec.so", d + "/libbad_spec.so");
  { std::ofstream(d + "/libjunk.so") << "not a library"; }
  PluginRegistry registry;
  const std::vector<std::string> refused = registry.LoadDirectory(d, Rules());
  ASSERT_EQ(refused.size(), 3u);
  EXPECT_NE(
      refused[0].find("libbad_spec.so: refused: knowledge source 'vision.colour' names unknown "
                      "descriptor 'surface.colour'; add it to rules/descriptors.json"),
      std::string::npos)
      << refused[0];
  EXPECT_NE(refused[1].find("libjunk.so: refused: cannot load it"), std::string::npos)
      << refused[1];
  EXPECT_NE(refused[2].find("libold_version.so: refused: built for plugin API version 0, this aexd "
                            "speaks version 3; rebuild it"),
            std::string::npos)
      << refused[2];
  ASSERT_EQ(registry.knowledge_sources().size(), 2u);
  EXPECT_EQ(registry.knowledge_sources()[0]->spec().name, "vision.localize_objects");
}

// Every mechanism the plugins bring agrees with the rules' dependency matrix: it needs each
// dependency of what it produces (Table 3.4) unless it produces that too, and its sensor can
// extract each product (Table 3.5); and every sensor-extractable descriptor of the camera, the
// laser and the wrist, and the pad's imprint, edges and vertices, has a mechanism.
TEST(PluginRegistryTest, ThePluginsAndTheRulesAgree) {
  const rules::Rulebook rules = Rules();
  PluginRegistry registry;
  ASSERT_TRUE(registry.LoadDirectory(AEX_PLUGIN_DIR, rules).empty());
  std::set<std::pair<std::string, std::string>> covered;
  for (const auto& ks : registry.knowledge_sources()) {
    const Spec& spec = ks->spec();
    EXPECT_EQ(PluginRegistry::Check(spec, rules), "") << spec.name;
    for (const std::string& d : spec.produces) {
      const rules::DescriptorRule* rule = rules.descriptor(d);
      ASSERT_NE(rule, nullptr) << d;
      for (const std::string& dep : rule->depends_on) {
        const bool needed =
            std::find(spec.needs.begin(), spec.needs.end(), dep) != spec.needs.end();
        const bool made =
            std::find(spec.produces.begin(), spec.produces.end(), dep) != spec.produces.end();
        EXPECT_TRUE(needed || made) << spec.name << " produces " << d << " without needing " << dep;
      }
      EXPECT_NE(rules.extraction(d, spec.sensor), nullptr)
          << spec.name << ": " << spec.sensor << " cannot extract " << d;
      covered.insert({d, spec.sensor});
    }
  }
  for (const rules::Extraction& e : rules.extractions()) {
    // The pad's surface type and adjacent surfaces come later.
    if (e.sensor == "tactile" &&
        (e.descriptor == "object.surface_type" || e.descriptor == "surface.adjacent"))
      continue;
    EXPECT_TRUE(covered.count({e.descriptor, e.sensor}))
        << "no mechanism extracts " << e.descriptor << " with " << e.sensor;
  }
}

TEST(PluginRegistryTest, ASpecMustAgreeWithTheRules) {
  const rules::Rulebook rules = Rules();
  EXPECT_EQ(PluginRegistry::Check(
                {"range.surface_normal", "range", {"object.position"}, {"surface.plane"}}, rules),
            "");
  EXPECT_EQ(PluginRegistry::Check({"range.surface_normal", "range", {}, {"surface.plane"}}, rules),
            "knowledge source 'range.surface_normal' produces 'surface.plane', which depends on "
            "'object.position' (rules/descriptors.json), but does not declare that it needs it");
  EXPECT_EQ(
      PluginRegistry::Check({"vision.normals", "vision", {"object.position"}, {"surface.plane"}},
                            rules),
      "knowledge source 'vision.normals' produces 'surface.plane' with sensor 'vision', which "
      "rules/costs.json does not list as able to extract it");
  EXPECT_EQ(
      PluginRegistry::Check({"x.y", "sonar", {}, {}}, rules),
      "knowledge source 'x.y' uses unknown sensor 'sonar'; expected one of rules/sensors.json");
}

TEST(VisionPluginTest, LocalizesScene1ThroughTheBlackboard) {
  using namespace aex::drivers::sim;
  using namespace aex::blackboard;
  PluginRegistry registry;
  ASSERT_TRUE(registry.LoadDirectory(AEX_PLUGIN_DIR, Rules()).empty());
  KnowledgeSource& vision = *Find(registry, "vision.localize_objects");
  KnowledgeSource& height = *Find(registry, "range.centroid_height");

  auto cell = aex::testing::SimCell::FromSceneFile("experiment-1.json");
  Blackboard* bb = cell->bb.get();
  const SessionId session = cell->session;
  const EntityId workspace = cell->workspace;
  const Scene& scene = cell->scene;
  const Devices& devices = cell->devices;

  const std::vector<EntityId> targets = vision.Targets(*bb->snapshot());
  ASSERT_EQ(targets, std::vector<EntityId>{workspace});
  ActionId a = *bb->BeginAction({session, vision.spec().name, vision.spec().sensor, workspace});
  ActionBatch batch;
  vision.Run(workspace, *bb->snapshot(), devices, &batch);
  ASSERT_FALSE(batch.failed()) << batch.reason();
  ASSERT_TRUE(bb->Commit(a, std::move(batch)).ok());

  Snapshot s = bb->snapshot();
  EXPECT_EQ(std::get<int64_t>(s->Current(workspace, "workspace.object_count")->value), 1);
  const auto objects = s->Children(workspace, EntityKind::kObject);
  ASSERT_EQ(objects.size(), 1u);
  const Vec3 seen = std::get<Vec3>(s->Current(objects[0], "object.position")->value);
  const Vec3 truth = GroundTruth(scene.objects[0])->centroid;
  EXPECT_LT((seen - truth).head<2>().norm(), 0.002);
  EXPECT_EQ(s->ObservationsOf(a).size(), 2u);  // the image and the thresholded image

  // Then the laser at that centroid: the position becomes 3-D, superseding vision's.
  ASSERT_EQ(height.Targets(*s), std::vector<EntityId>{objects[0]});
  ActionId h = *bb->BeginAction({session, height.spec().name, height.spec().sensor, objects[0]});
  ActionBatch measure;
  height.Run(objects[0], *s, devices, &measure);
  ASSERT_FALSE(measure.failed()) << measure.reason();
  EXPECT_GT(measure.robot_time_s(), 0.0);
  ASSERT_TRUE(bb->Commit(h, std::move(measure)).ok());
  s = bb->snapshot();
  const Descriptor* p3 = s->Current(objects[0], "object.position");
  EXPECT_EQ(p3->provenance.sensor, "range");
  const Vec3 top = std::get<Vec3>(p3->value);
  // The truth: the block's top straight above that point (about 48 mm).
  auto truth_top =
      cell->world->Cast(geometry::Ray(Vec3(top.x(), top.y(), 1.0), -Vec3::UnitZ()), 2.0);
  ASSERT_TRUE(truth_top.has_value());
  EXPECT_NEAR(top.z(), truth_top->point.z(), 0.001);
  EXPECT_GT(top.z(), 0.04);
  EXPECT_TRUE(height.Targets(*s).empty());  // done for this object

  // With the camera gone, the run fails with a reason and posts nothing.
  ActionId b = *bb->BeginAction({session, vision.spec().name, vision.spec().sensor, workspace});
  ActionBatch none;
  vision.Run(workspace, *bb->snapshot(), Devices{}, &none);
  EXPECT_TRUE(none.failed());
  EXPECT_EQ(none.reason(), "sensor failed: no camera in this cell");
  EXPECT_TRUE(bb->Commit(b, std::move(none)).ok());
}

}  // namespace
}  // namespace aex::knowledge_sources
