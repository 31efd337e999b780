// Key overrides applied to the text of an MJCF file, before MuJoCo parses it: a key of a biomorph
// plugin instance (<plugin plugin="biomorph.*"><instance name="N"><config key="K" value="V"/>) or a
// token of a custom text element of key=value tokens (<text name="N" data="K=V ...">). MuJoCo's C
// API offers no way to set a plugin instance's configuration in an mjSpec, and writing a spec back
// to XML rounds its numbers; so the file's own text is edited, every other byte kept, and the
// result parsed by MuJoCo in place of the file (model_loader.cc, through a VFS under the file's
// name, so that relative assets and includes resolve as before).
//
// The edit understands MJCF as MuJoCo writes and reads it: attributes in single or double quotes, in
// any order, tags across lines, comments skipped. The element must be in the file itself (not in
// an <include>d file).
#pragma once

#include <string>
#include <vector>

namespace biomorph {

struct ConfigOverride;

namespace internal {

// `xml` with `o` applied: the value of the instance's <config> with that key replaced, or a
// <config> added to the instance; or the text element's token replaced or appended. Returns false
// (xml unchanged) when the file has no biomorph plugin instance and no text element named o.element.
bool ApplyOverride(std::string& xml, const ConfigOverride& o);

// The names an override may address in `xml`: biomorph plugin instances, then custom text elements.
std::vector<std::string> OverridableElements(const std::string& xml);

}  // namespace internal
}  // namespace biomorph
