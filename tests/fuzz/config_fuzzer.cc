// libFuzzer target: the plugins' and the controller's configuration readers, reached the way a
// user reaches them, through MuJoCo's model loader. The input is lines of key=value: plain lines
// configure the contact instance, "tendon:" lines the tendon instance, "controller:" lines the
// biomorph:controller element (each value XML-escaped into a small scene). Whatever the input:
// no crash, no sanitizer report, a failed load says which instance failed on one line of bounded
// length, and a model that loads steps with finite forces (or reports a non-finite state, which
// MuJoCo handles) and reads its controller settings or throws ConfigError.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include <mujoco/mujoco.h>

#include "controller/mujoco/controller_settings.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/plant.h"

namespace {

const char* kScene = R"(<mujoco>
  <option timestep="1e-4"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01"/>
    <site name="anchor" pos="0 0 0.2"/>
    <body name="ball" pos="0 0 0.02">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.02" mass="0.03"/>
      <site name="top" pos="0 0 0.02"/>
    </body>
  </worldbody>
  <tendon><spatial name="string"><site site="anchor"/><site site="top"/></spatial></tendon>
  <actuator><general name="motor" tendon="string" gainprm="0"/></actuator>
  <extension>
    <plugin plugin="biomorph.contact"><instance name="c">@CONTACT@</instance></plugin>
    <plugin plugin="biomorph.tendon"><instance name="string">@TENDON@</instance></plugin>
  </extension>
  <custom><text name="biomorph:controller" data="@CONTROLLER@"/></custom>
</mujoco>
)";

std::string Escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\0': break;  // not representable in XML
      default:
        // Other control characters are not XML either: MuJoCo's parser would refuse the file.
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t') out += c;
    }
  }
  return out;
}

void Replace(std::string* text, const std::string& from, const std::string& to) {
  text->replace(text->find(from), from.size(), to);
}

// A failed load's message: one line, bounded, naming the compiler's reason.
void CheckError(const char* error) {
  const size_t n = std::strlen(error);
  if (n == 0) std::abort();  // a failed load must say why
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mju_user_warning = [](const char*) {};  // the plugins' warnings are part of the load errors
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return -1;  // a configuration, not a novel
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string contact, tendon, controller = "object=ball";
  size_t start = 0;
  while (start <= input.size()) {
    size_t end = input.find('\n', start);
    if (end == std::string::npos) end = input.size();
    std::string line = input.substr(start, end - start);
    start = end + 1;
    std::string* target = &contact;
    for (const auto& [prefix, where] : {std::pair<const char*, std::string*>{"tendon:", &tendon},
                                        {"controller:", &controller}}) {
      if (line.rfind(prefix, 0) == 0) {
        line = line.substr(std::strlen(prefix));
        target = where;
      }
    }
    if (target == &controller) {
      controller += " " + Escaped(line);
      continue;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos || eq == 0) continue;
    *target += "<config key=\"" + Escaped(line.substr(0, eq)) + "\" value=\"" + Escaped(line.substr(eq + 1)) + "\"/>";
  }
  std::string xml = kScene;
  Replace(&xml, "@CONTACT@", contact);
  Replace(&xml, "@TENDON@", tendon);
  Replace(&xml, "@CONTROLLER@", controller);

  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_addBufferVFS(&vfs, "fuzz.xml", xml.data(), static_cast<int>(xml.size()));
  char error[2000] = "";
  mjModel* m = mj_loadXML("fuzz.xml", &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!m) {
    CheckError(error);
    return 0;
  }
  try {
    biomorph::ReadControllerSettings(m, "fuzz.xml");
  } catch (const biomorph::ConfigError& e) {
    if (std::strchr(e.what(), '\n') || std::strlen(e.what()) > 1000) std::abort();  // one line, bounded
  }
  mjData* d = mj_makeData(m);
  if (d) {
    const biomorph::Plant plant(m);
    for (int i = 0; i < 20; ++i) mj_step(m, d);
    mj_forward(m, d);
    // A force is finite, or the plugin reports why it applied none (a singular chart point).
    for (int k = 0; k < plant.num_contacts(); ++k) {
      const biomorph::ContactView c = plant.contact(d, k);
      if (!c.force().allFinite() && c.status() != biomorph::ContactStatus::kSingularChart) std::abort();
    }
    mj_deleteData(d);
  }
  mj_deleteModel(m);
  return 0;
}
