// `biomorph analyze MODEL`: the force distribution at the initial configuration (s, r, dim E, the
// optimizer's result and every margin) as a table, or JSON with --json. With --preload it prints
// only the commanded forces and tensions fbar* as the plugin's `preload` keys (JSON: contact name ->
// constrained components in the key's order, tendon name -> tension): a model that carries them
// starts in static equilibrium with the controller's first request (thesis eq. 2.47's fbar^, the
// forces at the reference equilibrium). scripts/make_hand.py reads them from models/hand3_preload.json.
#pragma once

#include "cli/command_line.h"

namespace biomorph {

int RunAnalyze(const AnalyzeOptions& options);  // throws CliError

}  // namespace biomorph
