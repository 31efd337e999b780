// The plant monitor (controller/mujoco/plant_monitor.h) finds the smallest margin among every
// bound: a ball resting on the floor (models/sphere_plane.xml, 30 g: p_n = m g, no tangential
// force) with one bound at a time made the binding one, against the margins computed here from
// the plugin's reported force.
#include "tests/control/hand_scenario.h"

namespace biomorph {
namespace {

struct MonitoredBound {
  const char* sentence;
  const char* configs;  // <config> elements added to the ball's contact
  const char* where;    // what the monitor must name
  double (*margin)(const Vec3& p);
};

std::vector<MonitoredBound> MonitoredBounds() {
  return {
      {"ANormalForceBelowFmin", R"(<config key="fmin" value="0.5"/>)", "normal (p_n - f_min)",
       [](const Vec3& p) { return p.z() - 0.5; }},
      {"AForceModuleAboveFmax", R"(<config key="fmax" value="0.1"/>)", "module (f_max - |p|)",
       [](const Vec3& p) { return 0.1 - p.norm(); }},
      // mu = 0 with the weight's tangential round-off: the cone margin -|p_t| is the smallest.
      {"AFrictionlessCone", R"(<config key="friction" value="0"/>)", "friction (mu p_n - |p_t|)",
       [](const Vec3& p) { return -std::hypot(p.x(), p.y()); }},
  };
}

TEST(PlantMonitor, NamesTheBindingBoundWithItsMargin) {
  for (const MonitoredBound& c : MonitoredBounds()) {
    SCOPED_TRACE(c.sentence);
    std::ifstream in(std::string(BIOMORPH_MODEL_DIR) + "/sphere_plane.xml");
    std::stringstream text;
    text << in.rdbuf();
    int inserted = 0;
    const std::string xml = ReplaceAll(text.str(), "<config key=\"damping\" value=\"2,2e-4\"/>",
                                       std::string("<config key=\"damping\" value=\"2,2e-4\"/>") + c.configs, &inserted);
    ASSERT_EQ(inserted, 1);
    const std::string path = ::testing::TempDir() + "/monitor_" + c.sentence + ".xml";
    std::ofstream(path) << xml;
    ModelPtr model = LoadModel(path);
    const mjModel* m = model.get();
    DataPtr data = MakeData(m);
    mjData* d = data.get();
    while (d->time < 0.3) mj_step(m, d);  // the contact's oscillation has died out
    mj_forward(m, d);
    PlantMonitor monitor(m, d);
    monitor.Observe(m, d);
    const Plant plant(m);
    const ContactView contact = plant.contact(d, 0);
    const Vec3 p = contact.force().head<3>();
    EXPECT_NEAR(p.z(), m->body_mass[1] * 9.81, 1e-3) << "the ball's weight";
    EXPECT_NEAR(monitor.worst_contact().value, c.margin(p), 1e-12);
    EXPECT_LE(monitor.worst_contact().value, 0.0);
    EXPECT_EQ(monitor.worst_contact().where, "contact ball_floor " + std::string(c.where));
  }
}

}  // namespace
}  // namespace biomorph
