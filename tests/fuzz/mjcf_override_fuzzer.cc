// libFuzzer target: --set on a model file's text (plugin/mujoco/mjcf_override.h). The input's first
// line is the override (ELEMENT.KEY=VALUE), the rest the MJCF text, any bytes. Whatever the input:
// no crash and no sanitizer report; an override that does not apply leaves the text as it was; one
// that applies is idempotent (applying it again changes nothing) and its element stays addressable.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "plugin/mujoco/mjcf_override.h"
#include "plugin/mujoco/model_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 8192) return -1;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t newline = input.find('\n');
  if (newline == std::string::npos) return 0;
  biomorph::ConfigOverride o;
  try {
    o = biomorph::ParseConfigOverride(input.substr(0, newline));
  } catch (const biomorph::ConfigError&) {
    return 0;
  }
  const std::string original = input.substr(newline + 1);
  std::string xml = original;
  if (!biomorph::internal::ApplyOverride(xml, o)) {
    if (xml != original) std::abort();  // not applied: untouched
    return 0;
  }
  std::string again = xml;
  if (!biomorph::internal::ApplyOverride(again, o) || again != xml) std::abort();  // idempotent
  bool listed = false;
  for (const std::string& name : biomorph::internal::OverridableElements(xml)) listed |= name == o.element;
  if (!listed) std::abort();
  return 0;
}
