#include "render/overlay.h"

#include <stdexcept>
#include <utility>

namespace biomorph {

namespace {

class SceneHookOverlay final : public Overlay {
 public:
  explicit SceneHookOverlay(std::function<void(mjvScene*)> fn) : fn_(std::move(fn)) {}
  void AddGeoms(const mjModel*, const mjData*, mjvScene* scn) override { fn_(scn); }

 private:
  std::function<void(mjvScene*)> fn_;
};

}  // namespace

std::shared_ptr<Overlay> MakeSceneHook(std::function<void(mjvScene*)> fn) {
  if (!fn) throw std::invalid_argument("MakeSceneHook: empty function");
  return std::make_shared<SceneHookOverlay>(std::move(fn));
}

}  // namespace biomorph
