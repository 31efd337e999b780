// Runs another program with its arguments passed as they are (posix_spawn, no shell: no argument is
// ever interpreted), and waits for it.
#pragma once

#include <string>
#include <vector>

namespace biomorph {

// argv[0] is the program's path. Returns its exit status, or -1 when it could not be started or
// did not exit normally; *error says why.
int RunProgram(const std::vector<std::string>& argv, std::string* error);

}  // namespace biomorph
