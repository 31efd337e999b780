// `biomorph analyze MODEL`: the force distribution at the initial configuration (s, r, dim E, the
// optimizer's result and every margin) as a table, or JSON with --json, headed by its verdict:
// feasible (exit 0) when every commanded force and tension keeps its bounds, infeasible or singular
// (exit 1) otherwise. With --preload it prints
// only the commanded forces and tensions fbar* as the plugin's `preload` keys (JSON: contact name ->
// constrained components in the key's order, tendon name -> tension): a model that carries them
// starts in static equilibrium with the controller's first request (thesis eq. 2.47's fbar^, the
// forces at the reference equilibrium; the hand generator computes the same numbers itself).
#pragma once

#include "cli/command_line.h"

namespace biomorph {

int RunAnalyze(const AnalyzeOptions& options);  // throws CliError

}  // namespace biomorph
