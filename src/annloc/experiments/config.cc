#include "annloc/experiments/config.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"

namespace annloc {

namespace {

std::string Position(const std::string& source, const YAML::Mark& mark) {
  if (mark.is_null()) return source + ": ";
  return source + ":" + std::to_string(mark.line + 1) + ": ";
}

// A deep copy without source positions (for values that came from --set).
YAML::Node WithoutMarks(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      return YAML::Node(n.Scalar());
    case YAML::NodeType::Sequence: {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& e : n) out.push_back(WithoutMarks(e));
      return out;
    }
    case YAML::NodeType::Map: {
      YAML::Node out(YAML::NodeType::Map);
      for (const auto& kv : n) out[kv.first.Scalar()] = WithoutMarks(kv.second);
      return out;
    }
    default:
      return YAML::Node();
  }
}

}  // namespace

namespace config_internal {
YAML::Node YamlNumber(double value) {
  if (std::isnan(value)) return YAML::Node(".nan");
  if (std::isinf(value)) return YAML::Node(value > 0 ? ".inf" : "-.inf");
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return YAML::Node(std::string(buf, res.ptr));
}
}  // namespace config_internal

ConfigReader::ConfigReader(const YAML::Node& node, std::string source, std::string path)
    : node_(node), source_(std::move(source)), path_(std::move(path)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw InputError(Position(source_, node_.Mark()) +
                     (path_.empty() ? std::string("the config")
                                    : "'" + path_.substr(0, path_.size() - 1) + "'") +
                     " must be a mapping of key: value");
  }
}

YAML::Node ConfigReader::Lookup(const std::string& key) {
  known_.insert(key);
  if (!node_ || !node_.IsMap()) return YAML::Node();
  const YAML::Node& n = node_;
  return n[key];
}

std::string ConfigReader::KeyName(const std::string& key) const { return path_ + key; }

std::string ConfigReader::Where(const std::string& key) const {
  if (node_ && node_.IsMap()) {
    const YAML::Node& n = node_;
    const YAML::Node v = n[key];
    if (v) return Position(source_, v.Mark());
  }
  return source_ + ": ";
}

void ConfigReader::BadType(const std::string& key, const std::string& type) const {
  const YAML::Node& n = node_;
  const YAML::Node v = n[key];
  std::string got;
  if (v.IsScalar()) {
    got = "'" + v.Scalar() + "'";
  } else if (v.IsSequence()) {
    got = "a list";
  } else if (v.IsMap()) {
    got = "a mapping";
  }
  std::string message = Where(key);
  message += "key '" + KeyName(key) + "' must be " + type;
  if (!got.empty()) message += ", got " + got;
  throw InputError(message);
}

std::string ConfigReader::GetChoice(const std::string& key, const std::string& default_value,
                                    const std::vector<std::string>& choices) {
  const std::string v = Get<std::string>(key, default_value);
  if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw InputError(Where(key) + "key '" + KeyName(key) + "' must be one of " + list + ", got '" +
                     v + "'");
  }
  return v;
}

bool ConfigReader::Has(const std::string& key) {
  const YAML::Node n = Lookup(key);
  return n && !n.IsNull();
}

ConfigReader& ConfigReader::Section(const std::string& key) {
  auto it = sections_.find(key);
  if (it != sections_.end()) return *it->second;
  const YAML::Node n = Lookup(key);
  auto child = std::make_unique<ConfigReader>(n, source_, path_ + key + ".");
  if (!values_.count(key)) order_.push_back(key);
  return *sections_.emplace(key, std::move(child)).first->second;
}

void ConfigReader::Finish() const {
  if (node_ && node_.IsMap()) {
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (known_.count(key)) continue;
      std::string known;
      for (const auto& k : order_) known += (known.empty() ? "" : ", ") + k;
      for (const auto& k : known_) {  // keys only tested with Has()
        if (std::find(order_.begin(), order_.end(), k) == order_.end()) {
          known += (known.empty() ? "" : ", ") + k;
        }
      }
      std::string message = Position(source_, kv.first.Mark());
      message += "unknown key '" + KeyName(key) + "'";
      message +=
          known.empty() ? std::string(" (this config takes no keys)") : " (known: " + known + ")";
      throw InputError(message);
    }
  }
  for (const auto& [key, section] : sections_) section->Finish();
  if (stop_after_finish_) throw ConfigChecked{Effective()};
}

YAML::Node ConfigReader::Effective() const {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& key : order_) {
    auto s = sections_.find(key);
    if (s != sections_.end()) {
      out[key] = s->second->Effective();
    } else {
      out[key] = values_.at(key);
    }
  }
  return out;
}

void ApplyOverride(YAML::Node& config, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  const std::string where = "--set '" + assignment + "': ";
  if (eq == std::string::npos || eq == 0) {
    throw InputError(where + "expected key=value");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = WithoutMarks(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    throw InputError(where + "invalid YAML value: " + e.msg);
  }
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (parts.back().empty()) throw InputError(where + "empty key component");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (!config || config.IsNull()) config = YAML::Node(YAML::NodeType::Map);
  if (!config.IsMap()) throw InputError(where + "the config is not a mapping");
  YAML::Node node = config;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const YAML::Node existing = node[parts[i]];
    if (!existing.IsDefined() || existing.IsNull()) {
      node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    } else if (!existing.IsMap()) {
      throw InputError(where + "'" + parts[i] + "' is not a section");
    }
    const YAML::Node next = node[parts[i]];
    node.reset(next);
  }
  node[parts.back()] = value;
}

namespace {

// Throws InputError at the second occurrence of a key in any mapping of
// 'n' (yaml-cpp keeps both and lookups would silently take the first).
void RejectDuplicateKeys(const YAML::Node& n, const std::string& source, int depth = 0) {
  if (depth > 64) throw InputError(Position(source, n.Mark()) + "the config nests too deeply");
  if (n.IsSequence()) {
    for (const auto& item : n) RejectDuplicateKeys(item, source, depth + 1);
  } else if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
      if (!kv.first.IsScalar()) {
        throw InputError(Position(source, kv.first.Mark()) + "a key must be a plain name");
      }
      if (!seen.insert(key).second) {
        throw InputError(Position(source, kv.first.Mark()) + "duplicate key '" + key + "'");
      }
      RejectDuplicateKeys(kv.second, source, depth + 1);
    }
  }
}

}  // namespace

YAML::Node ParseConfigText(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(Position(source, e.mark) + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": " + e.msg);
  }
  if (!root || root.IsNull()) {
    throw InputError(source + ": the config is empty (expected a mapping of keys)");
  }
  if (!root.IsMap()) {
    throw InputError(Position(source, root.Mark()) +
                     "a config is a mapping of keys (key: value lines)");
  }
  RejectDuplicateKeys(root, source);
  return root;
}

YAML::Node LoadConfigFile(const std::string& path) {
  if (path.empty()) return YAML::Node();
  return ParseConfigText(io::ReadFile(path), path);
}

}  // namespace annloc
