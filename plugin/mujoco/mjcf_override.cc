#include "plugin/mujoco/mjcf_override.h"

#include <cctype>
#include <sstream>

#include "plugin/mujoco/model_loader.h"

namespace biomorph::internal {
namespace {

struct Attribute {
  std::string name, value;          // value unescaped
  size_t value_begin = 0, value_end = 0;  // the raw value's bytes in the text (inside the quotes)
  char quote = '"';
};

struct Tag {
  size_t begin = 0, end = 0;  // '<' and one past '>'
  std::string name;
  bool closing = false, self_closing = false;
  std::vector<Attribute> attributes;
  const Attribute* Find(const std::string& attribute) const {
    for (const Attribute& a : attributes) {
      if (a.name == attribute) return &a;
    }
    return nullptr;
  }
  std::string Value(const std::string& attribute) const {
    const Attribute* a = Find(attribute);
    return a ? a->value : "";
  }
};

std::string Unescaped(const std::string& raw) {
  static const std::pair<const char*, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (size_t i = 0; i < raw.size();) {
    bool replaced = false;
    for (const auto& [entity, c] : kEntities) {
      if (raw.compare(i, std::char_traits<char>::length(entity), entity) == 0) {
        out += c;
        i += std::char_traits<char>::length(entity);
        replaced = true;
        break;
      }
    }
    if (!replaced) out += raw[i++];
  }
  return out;
}

std::string Escaped(const std::string& text, char quote) {
  std::string out;
  for (char c : text) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == quote) out += quote == '"' ? "&quot;" : "&apos;";
    else out += c;
  }
  return out;
}

// Every element tag of xml in order (comments, processing instructions, CDATA and declarations
// skipped). A malformed tag ends the scan: MuJoCo reports the file's own error when it parses it.
std::vector<Tag> Tags(const std::string& xml) {
  std::vector<Tag> tags;
  size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    const auto skip = [&](const char* open, const char* close) {
      if (xml.compare(i, std::char_traits<char>::length(open), open) != 0) return false;
      const size_t end = xml.find(close, i);
      i = end == std::string::npos ? xml.size() : end + std::char_traits<char>::length(close);
      return true;
    };
    if (skip("<!--", "-->") || skip("<![CDATA[", "]]>") || skip("<?", "?>") || skip("<!", ">")) continue;
    Tag tag;
    tag.begin = i++;
    if (i < xml.size() && xml[i] == '/') tag.closing = true, ++i;
    while (i < xml.size() && (std::isalnum(static_cast<unsigned char>(xml[i])) || xml[i] == '_' || xml[i] == ':' ||
                              xml[i] == '-')) {
      tag.name += xml[i++];
    }
    while (i < xml.size()) {
      while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i]))) ++i;
      if (i >= xml.size()) return tags;
      if (xml[i] == '>') break;
      if (xml.compare(i, 2, "/>") == 0) {
        tag.self_closing = true;
        ++i;
        break;
      }
      Attribute a;
      while (i < xml.size() && !std::isspace(static_cast<unsigned char>(xml[i])) && xml[i] != '=' && xml[i] != '>') {
        a.name += xml[i++];
      }
      while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i]))) ++i;
      if (i >= xml.size() || xml[i] != '=') return tags;
      ++i;
      while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i]))) ++i;
      if (i >= xml.size() || (xml[i] != '"' && xml[i] != '\'')) return tags;
      a.quote = xml[i++];
      a.value_begin = i;
      const size_t close = xml.find(a.quote, i);
      if (close == std::string::npos) return tags;
      a.value_end = close;
      a.value = Unescaped(xml.substr(i, close - i));
      i = close + 1;
      tag.attributes.push_back(a);
    }
    tag.end = ++i;
    tags.push_back(tag);
  }
  return tags;
}

bool IsBiomorphPlugin(const Tag& t) {
  return !t.closing && !t.self_closing && t.name == "plugin" && t.Value("plugin").rfind("biomorph.", 0) == 0;
}

// "key=value" tokens with `key` replaced (or appended).
std::string WithToken(const std::string& data, const std::string& key, const std::string& value) {
  std::istringstream in(data);
  std::string token, out;
  bool replaced = false;
  while (in >> token) {
    if (token.compare(0, key.size() + 1, key + "=") == 0) {
      token = key + "=" + value;
      replaced = true;
    }
    out += (out.empty() ? "" : " ") + token;
  }
  if (!replaced) out += (out.empty() ? "" : " ") + key + "=" + value;
  return out;
}

void ReplaceValue(std::string& xml, const Attribute& a, const std::string& value) {
  xml.replace(a.value_begin, a.value_end - a.value_begin, Escaped(value, a.quote));
}

}  // namespace

bool ApplyOverride(std::string& xml, const ConfigOverride& o) {
  const std::vector<Tag> tags = Tags(xml);
  bool in_plugin = false;
  for (size_t k = 0; k < tags.size(); ++k) {
    const Tag& t = tags[k];
    if (IsBiomorphPlugin(t)) in_plugin = true;
    if (t.closing && t.name == "plugin") in_plugin = false;
    if (in_plugin && !t.closing && t.name == "instance" && t.Value("name") == o.element) {
      const std::string config = "<config key=\"" + Escaped(o.key, '"') + "\" value=\"" + Escaped(o.value, '"') + "\"/>";
      if (t.self_closing) {  // <instance name="N"/>: no key yet
        xml.replace(t.end - 2, 2, ">" + config + "</instance>");
        return true;
      }
      for (size_t c = k + 1; c < tags.size(); ++c) {
        const Tag& child = tags[c];
        if (child.closing && child.name == "instance") {
          xml.insert(child.begin, config);
          return true;
        }
        const Attribute* value = child.Find("value");
        if (child.name == "config" && child.Value("key") == o.key && value) {
          ReplaceValue(xml, *value, o.value);
          return true;
        }
      }
      return false;  // an instance that never closes: MuJoCo reports the file's error
    }
    if (!t.closing && t.name == "text" && t.Value("name") == o.element) {
      if (const Attribute* data = t.Find("data")) {
        ReplaceValue(xml, *data, WithToken(data->value, o.key, o.value));
      } else {
        xml.insert(t.end - (t.self_closing ? 2 : 1), " data=\"" + Escaped(o.key + "=" + o.value, '"') + "\"");
      }
      return true;
    }
  }
  return false;
}

std::vector<std::string> OverridableElements(const std::string& xml) {
  std::vector<std::string> instances, texts;
  bool in_plugin = false;
  for (const Tag& t : Tags(xml)) {
    if (IsBiomorphPlugin(t)) in_plugin = true;
    if (t.closing && t.name == "plugin") in_plugin = false;
    if (in_plugin && !t.closing && t.name == "instance") instances.push_back(t.Value("name"));
    if (!t.closing && t.name == "text") texts.push_back(t.Value("name"));
  }
  instances.insert(instances.end(), texts.begin(), texts.end());
  return instances;
}

}  // namespace biomorph::internal
