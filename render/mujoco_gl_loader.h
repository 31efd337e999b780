#pragma once
// Which OpenGL platform MuJoCo's GL loader will resolve its GL functions from, and making it OSMesa.
//
// MuJoCo resolves every GL function once per process, in the first mjr_makeContext, through one
// *GetProcAddress function. The loader of the pinned MuJoCo (4.1.0, read from libmujoco) chooses it:
//   1. MUJOCO_GL = "osmesa" / "egl" / "glx" or "glfw": that platform's function (OSMesaGetProcAddress,
//      eglGetProcAddress, glXGetProcAddressARB) if the process' global symbol table has it;
//   2. otherwise the first of eglGetProcAddress, OSMesaGetProcAddress, glXGetProcAddressARB found
//      in the global symbol table;
//   3. otherwise the first libGLX/libGL, libEGL or libOSMesa among the loaded libraries.
// biomorph's renderer draws into an OSMesa context, so any other choice gives black or corrupt
// images. biomorph links no EGL or GLX; a host process might (a viewer, Python with EGL).

#include <string>

namespace biomorph {

enum class GlPlatform { kNone, kOsMesa, kEgl, kGlx };

const char* GlPlatformName(GlPlatform platform);  // "none", "OSMesa", "EGL", "GLX"

// The platform the loader would choose now, following the three steps above (nothing is changed).
GlPlatform PredictMujocoGlPlatform();

// Called by OffscreenContext right before its mjr_makeContext. When the loader would choose
// another platform than OSMesa and MUJOCO_GL is unset, sets MUJOCO_GL=osmesa (setenv: once, while
// the first context is made; MUJOCO_GL is the switch MuJoCo's Python renderer uses too). Throws
// std::runtime_error naming the platform and the remedy when the choice is still not OSMesa (for
// example MUJOCO_GL=egl in a process that has libEGL loaded). After the first success MuJoCo's
// loader has made its choice for the process, and later calls return at once.
void SelectOsMesaForMujocoGl();

}  // namespace biomorph
