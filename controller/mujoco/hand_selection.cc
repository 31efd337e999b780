#include "controller/mujoco/hand_selection.h"

#include <algorithm>

#include "controller/mujoco/controller_settings.h"
#include "plugin/mujoco/config.h"

namespace biomorph {
namespace internal {

std::vector<int> TendonTrees(const mjModel* m, int tendon) {
  std::vector<int> trees;
  for (int w = m->tendon_adr[tendon]; w < m->tendon_adr[tendon] + m->tendon_num[tendon]; ++w) {
    const int id = m->wrap_objid[w];
    int body = -1;
    switch (m->wrap_type[w]) {
      case mjWRAP_JOINT: body = m->jnt_bodyid[id]; break;
      case mjWRAP_SITE: body = m->site_bodyid[id]; break;
      case mjWRAP_SPHERE:
      case mjWRAP_CYLINDER: body = m->geom_bodyid[id]; break;
      default: break;  // a pulley divides the path; it has no body
    }
    if (body >= 0 && m->body_treeid[body] >= 0) trees.push_back(m->body_treeid[body]);
  }
  std::sort(trees.begin(), trees.end());
  trees.erase(std::unique(trees.begin(), trees.end()), trees.end());
  return trees;
}

}  // namespace internal

namespace {

std::string BodyName(const mjModel* m, int body) {
  const char* name = mj_id2name(m, mjOBJ_BODY, body);
  if (name == nullptr || *name == '\0') return "body " + std::to_string(body);
  return "body \"" + std::string(name) + "\"";
}

}  // namespace

HandSelection SelectHand(const mjModel* m, const mjData* d, const Plant& plant, int object_body,
                         const std::string& model_path) {
  internal::DisjointSets trees(m->ntree);
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const ContactConfig& c = plant.contact(d, k).constants->config;
    const int a = m->body_treeid[c.side[0].body], b = m->body_treeid[c.side[1].body];
    if (a >= 0 && b >= 0) trees.Join(a, b);
  }
  const int held_root = trees.Find(m->body_treeid[object_body]);
  auto held = [&](int tree) { return tree >= 0 && trees.Find(tree) == held_root; };

  HandSelection out;
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const ContactConfig& c = plant.contact(d, k).constants->config;
    if (held(m->body_treeid[c.side[0].body]) || held(m->body_treeid[c.side[1].body])) out.contacts.push_back(k);
  }
  for (int j = 0; j < plant.num_tendons(); ++j) {
    const TendonConfig& config = plant.tendon(d, j).constants->config;
    const std::vector<int> touched = internal::TendonTrees(m, config.tendon);
    const auto inside = std::find_if(touched.begin(), touched.end(), held);
    if (inside == touched.end()) continue;
    const auto outside = std::find_if_not(touched.begin(), touched.end(), held);
    if (outside != touched.end()) {
      const char* object = mj_id2name(m, mjOBJ_BODY, object_body);
      throw ConfigError(ConfigMessage(
          model_path, config.element, "tendon", config.name,
          "spans the hand holding \"" + std::string(object ? object : "") + "\" and " +
              BodyName(m, m->tree_bodyadr[*outside]) +
              ", which no chain of biomorph contacts joins to that object: the controller models only the "
              "bodies so joined (join them by a contact, or route the tendon within one hand)"));
    }
    out.tendons.push_back(j);
  }
  if (out.contacts.empty()) {
    const char* object = mj_id2name(m, mjOBJ_BODY, object_body);
    throw ConfigError(ConfigMessage(model_path, kControllerElement, "object", object ? object : "",
                                    "is held by no biomorph contact: the controller's hand is the bodies that chains "
                                    "of biomorph contacts join to its object"));
  }
  int first = -1, count = 0;
  for (int body = 1; body < m->nbody; ++body) {
    if (m->body_dofnum[body] == 0) continue;
    if (held(m->body_treeid[body])) {
      for (int k = 0; k < m->body_dofnum[body]; ++k) out.dofs.push_back(m->body_dofadr[body] + k);
      continue;
    }
    if (first < 0) first = body;
    ++count;
  }
  std::sort(out.dofs.begin(), out.dofs.end());
  if (count == 1) out.left_out = BodyName(m, first) + " is";
  if (count > 1) {
    out.left_out = BodyName(m, first) + " and " + std::to_string(count - 1) + " other moving bod" +
                   (count == 2 ? "y are" : "ies are");
  }
  return out;
}

}  // namespace biomorph
