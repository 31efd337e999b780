// biomorph's MuJoCo engine plugins, `biomorph.contact` and `biomorph.tendon` (passive-force
// capability; one instance per contact and per tendon), registered when the library is loaded:
// by linking libbiomorph_plugin.so, or at run time with
//   mj_loadPluginLibrary("<prefix>/lib/libbiomorph_plugin.so");
// after which mj_loadXML and MuJoCo's tools (Python, the viewer) load models that declare them
// under <extension> (plugin/README.md). The library refuses to register, with a warning through
// mju_warning, when the MuJoCo library it runs against reports another version (mj_version) than
// the headers it was built with: MuJoCo's structs change layout between releases.
//
// The callbacks: init builds the instance's constants at the initial pose qpos0 (ContactPlugin /
// TendonPlugin) and reports a bad configuration as a load error (mju_warning + -1: the model
// compiler's error, a Python exception); destroy frees them; reset, copy, compute and visualize
// forward to them. No callback lets an exception reach MuJoCo's C frames.
#pragma once

#include <string>

namespace biomorph {

// True when biomorph.contact and biomorph.tendon are registered with MuJoCo in this process.
bool PluginsRegistered();

// The MuJoCo version biomorph was built against (mjVERSION_HEADER, e.g. 4001000) and its text.
int BuiltMujocoVersion();
std::string BuiltMujocoVersionString();

namespace internal {

// The message with which registration is refused when MuJoCo's library reports `library` but
// biomorph was built against `headers` (mj_version encoding); empty when they are equal.
std::string VersionMismatch(int library, int headers);

// The number of biomorph.contact and biomorph.tendon instances alive in this process (made by an
// init, not yet destroyed): one per instance per mjData.
int LiveInstances();

}  // namespace internal
}  // namespace biomorph
