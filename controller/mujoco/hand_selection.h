// Which of a model's bodies, dofs, contacts and tendons are the hand holding one object, so that
// a model may hold several hands, each with its own controller.
//
// The hand holding `object` is the moving bodies that chains of biomorph contacts join to it:
// bodies of one kinematic tree move together, and a contact joins the trees of its two bodies (a
// static body, the world or a palm, joins nothing). The controller's columns are those trees' dofs
// (the object's six among them), its contacts those on them, its tendons those whose path touches
// them. Every other moving body (a second hand, a loose ball) is not the controller's: the moving
// bodies it leaves out are named for a warning.
#pragma once

#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/mujoco/plant.h"

namespace biomorph {

struct HandSelection {
  std::vector<int> contacts;  // indices into the model's Plant of the contacts on the held trees (plant order)
  std::vector<int> tendons;   // the same for the tendons whose path touches a held tree
  std::vector<int> dofs;      // the held trees' dofs, ascending: the controller's columns
  // The moving bodies left out, as the subject of a sentence ("" when there are none):
  // 'body "h1_palm" is' or 'body "h1_f1_proximal" and 9 other moving bodies are'.
  std::string left_out;
};

// The hand holding object_body on m (d: an mjData of m, for the plugin instances' constants).
// Throws ConfigError naming model_path: for an object that no biomorph contact touches (it has no
// hand), and for a tendon whose path touches both a held tree and a moving tree outside them (its
// force would couple the hand to a body the controller does not model; naming the tendon's element
// and the body).
HandSelection SelectHand(const mjModel* m, const mjData* d, const Plant& plant, int object_body,
                         const std::string& model_path);

namespace internal {

// Disjoint sets of 0..n-1 (union-find with path halving).
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) {
    for (int k = 0; k < n; ++k) parent_[k] = k;
  }
  int Find(int k) {
    while (parent_[k] != k) k = parent_[k] = parent_[parent_[k]];
    return k;
  }
  void Join(int a, int b) { parent_[Find(a)] = Find(b); }

 private:
  std::vector<int> parent_;
};

// The kinematic trees a MuJoCo tendon's path touches through its sites, wrapping geoms and joints
// (ascending, each once; static bodies have none).
std::vector<int> TendonTrees(const mjModel* m, int tendon);

}  // namespace internal
}  // namespace biomorph
