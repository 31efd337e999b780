// The contact plugin's visualize callback, seen through MuJoCo's own mjv_updateScene alone (no
// biomorph renderer): with mjVIS_CONTACTFORCE one arrow per loaded contact, from the contact frame
// origin along the force on O, MuJoCo's length per newton; none with the flag off; with
// mjVIS_CONTACTPOINT one disc per contact across its normal, MuJoCo's contact-point size;
// mjvOption.offset shifts them like MuJoCo's own geoms; a full scene is left full, not overrun.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::ModelPath;

// The scene geoms that are not MuJoCo's model objects (objtype mjOBJ_UNKNOWN) of the given type.
std::vector<const mjvGeom*> Decorations(const mjvScene& scn, int type) {
  std::vector<const mjvGeom*> out;
  for (int i = 0; i < scn.ngeom; ++i) {
    const mjvGeom& g = scn.geoms[i];
    if (g.objtype == mjOBJ_UNKNOWN && g.category == mjCAT_DECOR && g.type == type) out.push_back(&g);
  }
  return out;
}

Vec3 Position(const mjvGeom& g) { return Vec3(g.pos[0], g.pos[1], g.pos[2]); }
Vec3 ZAxis(const mjvGeom& g) { return Vec3(g.mat[2], g.mat[5], g.mat[8]); }  // row-major: third column

class PluginVisualize : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadModel(ModelPath("hand3.xml"));
    data_ = MakeData(model_.get());
    for (int i = 0; i < 200; ++i) mj_step(model_.get(), data_.get());
    mj_forward(model_.get(), data_.get());  // the outputs at the present state
    ASSERT_EQ(data_->ncon, 0) << "no MuJoCo contact may add arrows of its own";
    mjv_defaultOption(&opt_);
    mjv_defaultCamera(&cam_);
    mjv_defaultPerturb(&pert_);
    mjv_defaultScene(&scn_);
    mjv_makeScene(model_.get(), &scn_, 2000);
  }
  void TearDown() override { mjv_freeScene(&scn_); }
  void Update() { mjv_updateScene(model_.get(), data_.get(), &opt_, &pert_, &cam_, mjCAT_ALL, &scn_); }

  ModelPtr model_;
  DataPtr data_;
  mjvOption opt_;
  mjvCamera cam_;
  mjvPerturb pert_;
  mjvScene scn_;
};

TEST_F(PluginVisualize, OneArrowPerLoadedContactAlongItsForce) {
  const mjModel* m = model_.get();
  const Plant plant(m);
  ASSERT_EQ(plant.num_contacts(), 12);
  opt_.flags[mjVIS_CONTACTFORCE] = 1;
  opt_.flags[mjVIS_CONTACTPOINT] = 0;
  Update();
  const std::vector<const mjvGeom*> arrows = Decorations(scn_, mjGEOM_ARROW);
  int loaded = 0;
  const double per_newton = m->vis.map.force / m->stat.meanmass;
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const ContactView c = plant.contact(data_.get(), k);
    const Vec3 f_W = c.rotation() * c.force().head<3>();
    if (f_W.norm() == 0.0) continue;
    ++loaded;
    int matches = 0;
    for (const mjvGeom* g : arrows) {
      if ((Position(*g) - c.origin()).norm() > 1e-6) continue;  // mjvGeom holds floats
      ++matches;
      EXPECT_GT(ZAxis(*g).dot(f_W.normalized()), 1.0 - 1e-6) << c.name();
      // Drawn m->vis.map.force / meanmass metres per newton. MuJoCo's renderer draws an
      // mjGEOM_ARROW half as long as its size[2] (plugin/mujoco/scene_geoms.h).
      const double drawn = 0.5 * g->size[2];
      EXPECT_NEAR(drawn, per_newton * f_W.norm(), 1e-6 * per_newton * f_W.norm()) << c.name();
      EXPECT_NEAR(g->size[0], m->vis.scale.forcewidth * m->stat.meansize, 1e-7) << c.name();
    }
    EXPECT_EQ(matches, 1) << c.name() << ": one arrow at the contact origin";
  }
  EXPECT_EQ(loaded, 12) << "every contact of the preloaded grasp is loaded";
  EXPECT_EQ(static_cast<int>(arrows.size()), loaded);
  EXPECT_TRUE(Decorations(scn_, mjGEOM_CYLINDER).empty()) << "no contact points with the flag off";

  opt_.flags[mjVIS_CONTACTFORCE] = 0;
  Update();
  EXPECT_TRUE(Decorations(scn_, mjGEOM_ARROW).empty());
}

TEST_F(PluginVisualize, ContactPointsAcrossTheNormal) {
  const mjModel* m = model_.get();
  const Plant plant(m);
  opt_.flags[mjVIS_CONTACTFORCE] = 0;
  opt_.flags[mjVIS_CONTACTPOINT] = 1;
  Update();
  const std::vector<const mjvGeom*> points = Decorations(scn_, mjGEOM_CYLINDER);
  EXPECT_EQ(static_cast<int>(points.size()), plant.num_contacts());
  EXPECT_TRUE(Decorations(scn_, mjGEOM_ARROW).empty());
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const ContactView c = plant.contact(data_.get(), k);
    int matches = 0;
    for (const mjvGeom* g : points) {
      if ((Position(*g) - c.origin()).norm() > 1e-6) continue;
      ++matches;
      EXPECT_GT(ZAxis(*g).dot(c.rotation().col(2)), 1.0 - 1e-6) << c.name();
      EXPECT_NEAR(g->size[2], m->vis.scale.contactheight * m->stat.meansize, 1e-7);
      EXPECT_NEAR(g->size[0], m->vis.scale.contactwidth * m->stat.meansize, 1e-7);
    }
    EXPECT_EQ(matches, 1) << c.name();
  }
}

TEST_F(PluginVisualize, TheSceneOffsetShiftsTheArrowsLikeMuJoCosGeoms) {
  const mjModel* m = model_.get();
  const Plant plant(m);
  opt_.flags[mjVIS_CONTACTFORCE] = 1;
  const int object_geom = mj_name2id(m, mjOBJ_GEOM, "object_sphere");
  ASSERT_GE(object_geom, 0);
  auto object_in_scene = [&]() -> Vec3 {
    for (int i = 0; i < scn_.ngeom; ++i) {
      if (scn_.geoms[i].objtype == mjOBJ_GEOM && scn_.geoms[i].objid == object_geom) return Position(scn_.geoms[i]);
    }
    ADD_FAILURE() << "the object is not in the scene";
    return Vec3::Zero();
  };
  Update();
  const Vec3 object0 = object_in_scene();
  const std::vector<const mjvGeom*> before = Decorations(scn_, mjGEOM_ARROW);
  ASSERT_FALSE(before.empty());
  std::vector<Vec3> positions;
  for (const mjvGeom* g : before) positions.push_back(Position(*g));

  const Vec3 offset(0.5, -0.25, 0.125);
  for (int i = 0; i < 3; ++i) opt_.offset[i] = static_cast<float>(offset(i));
  Update();
  const Vec3 mujoco_shift = object_in_scene() - object0;
  EXPECT_LT((mujoco_shift - offset).norm(), 1e-6) << "MuJoCo's own geom moved by " << mujoco_shift.transpose();
  const std::vector<const mjvGeom*> after = Decorations(scn_, mjGEOM_ARROW);
  ASSERT_EQ(after.size(), positions.size());
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_LT((Position(*after[i]) - positions[i] - mujoco_shift).norm(), 1e-6) << i;
  }
}

int g_warnings = 0;

TEST_F(PluginVisualize, AFullSceneIsNotOverrun) {
  mjv_freeScene(&scn_);
  mjv_defaultScene(&scn_);
  mjv_makeScene(model_.get(), &scn_, 3);
  opt_.flags[mjVIS_CONTACTFORCE] = 1;
  opt_.flags[mjVIS_CONTACTPOINT] = 1;
  g_warnings = 0;
  mju_user_warning = [](const char*) { ++g_warnings; };  // MuJoCo says the scene is full
  Update();
  mju_user_warning = nullptr;
  EXPECT_LE(scn_.ngeom, scn_.maxgeom);
  EXPECT_EQ(scn_.ngeom, 3);
  EXPECT_GE(g_warnings, 1);
}

}  // namespace
}  // namespace biomorph
