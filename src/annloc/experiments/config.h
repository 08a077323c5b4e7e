#ifndef ANNLOC_EXPERIMENTS_CONFIG_H_
#define ANNLOC_EXPERIMENTS_CONFIG_H_

// Typed, checked reading of an experiment's YAML config.
//
//   ConfigReader r(ctx.config, "rotation.yaml");
//   const int epochs = r.Get("epochs", ctx.quick ? 20 : 200, 1, 1000000);
//   const double lr = r.Get("learning_rate", 0.7);
//   ConfigReader& net = r.Section("network");
//   const auto hidden = net.Get("hidden", std::vector<int>{20});
//   r.Finish();                       // unknown keys -> InputError
//   result.config_used = r.Effective();  // every setting, defaults included
//
// Every Get() records the value actually used, so Effective() is the complete
// configuration of the run (written as config_used.yaml; feeding it back with
// --config reproduces the run).

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "annloc/common/error.h"
#include "yaml-cpp/yaml.h"

namespace annloc {

class ConfigReader {
 public:
  // 'node' is a mapping, or null/undefined for "all defaults". 'source'
  // names it in error messages (a file name, or "config"). 'path' is the
  // dotted key prefix of a section ("" at the top). Throws InputError if
  // 'node' is neither a map nor null.
  explicit ConfigReader(const YAML::Node& node, std::string source = "config",
                        std::string path = "");
  ConfigReader(ConfigReader&&) = default;
  ConfigReader& operator=(ConfigReader&&) = default;

  // Reads 'key' as T (bool, int, int64_t, uint64_t, double, std::string, or
  // std::vector of those), or returns 'default_value' if the key is absent or
  // null. Throws InputError "source:line: key 'k' must be <type>" if the
  // value does not convert. Reading the same key twice returns the same value.
  template <typename T>
  T Get(const std::string& key, const T& default_value);
  // String literals read as std::string.
  std::string Get(const std::string& key, const char* default_value) {
    return Get<std::string>(key, std::string(default_value));
  }
  // As Get(), and the value must lie in [min, max] (arithmetic T).
  template <typename T>
  T Get(const std::string& key, const T& default_value, const T& min, const T& max);
  // As Get<std::string>, and the value must be one of 'choices'.
  std::string GetChoice(const std::string& key, const std::string& default_value,
                        const std::vector<std::string>& choices);

  // True if the user gave 'key' (marks it as known).
  bool Has(const std::string& key);

  // A nested mapping (absent = empty). The returned reader is owned by this
  // one; Finish() and Effective() include it.
  ConfigReader& Section(const std::string& key);

  // Throws InputError naming the first key (with its line) that no Get()/
  // Section()/Has() asked for, listing the known keys. Checks sections
  // recursively. Call it after reading everything, before the real work.
  // A reader made with StopAfterFinish() then throws ConfigChecked.
  void Finish() const;

  // Makes Finish() throw ConfigChecked once the keys pass: runs an
  // experiment only as far as reading its config.
  void StopAfterFinish() { stop_after_finish_ = true; }

  // The effective configuration: every key read, with its value or default.
  YAML::Node Effective() const;

  // "source:line: " (line 1-based) for messages about 'key', or "source: "
  // when the key has no position (e.g. it came from --set).
  std::string Where(const std::string& key) const;
  // The dotted name of 'key', e.g. "network.hidden".
  std::string KeyName(const std::string& key) const;

 private:
  YAML::Node Lookup(const std::string& key);
  [[noreturn]] void BadType(const std::string& key, const std::string& type) const;

  YAML::Node node_;
  std::string source_;
  std::string path_;
  // Keys asked for (Get, Section, Has) and effective values in the order of
  // first use.
  std::set<std::string> known_;
  std::vector<std::string> order_;
  std::map<std::string, YAML::Node> values_;
  std::map<std::string, std::unique_ptr<ConfigReader>> sections_;
  bool stop_after_finish_ = false;
};

// Thrown by Finish() of a StopAfterFinish() reader whose keys are all known;
// 'effective' is its Effective() configuration.
struct ConfigChecked {
  YAML::Node effective;
};

// Applies one "--set key=value" override to 'config' (a map or null; a null
// node becomes a map). 'key' may be dotted ("network.hidden"); 'value' is
// parsed as YAML ("20", "true", "[20, 10]", "tanh"). Throws InputError
// "--set 'text': ..." if it is not of the form key=value.
void ApplyOverride(YAML::Node& config, const std::string& assignment);

// Loads a YAML config file (empty path = null node). Throws InputError
// "file:line: ..." on a syntax error, an empty file, a top level that is
// not a mapping, or a key given twice in one mapping; "cannot read 'file'"
// for a missing file or one that is not a regular file.
YAML::Node LoadConfigFile(const std::string& path);
// The same for text in memory; 'source' names it in messages.
YAML::Node ParseConfigText(const std::string& text, const std::string& source);

// ---------------------------------------------------------------------------
// Implementation of the templates.

namespace config_internal {
template <typename T>
struct TypeName;
template <>
struct TypeName<bool> {
  static constexpr const char* kName = "a boolean";
};
template <>
struct TypeName<int> {
  static constexpr const char* kName = "an integer";
};
template <>
struct TypeName<int64_t> {
  static constexpr const char* kName = "an integer";
};
template <>
struct TypeName<uint64_t> {
  static constexpr const char* kName = "a non-negative integer";
};
template <>
struct TypeName<double> {
  static constexpr const char* kName = "a number";
};
template <>
struct TypeName<std::string> {
  static constexpr const char* kName = "a string";
};
template <typename T>
struct TypeName<std::vector<T>> {
  // "a number" -> "a list of numbers".
  static std::string Name() {
    std::string one = TypeName<T>::kName;
    one = one.substr(one.find(' ') + 1);
    return "a list of " + one + "s";
  }
};
template <typename T>
std::string NameOf() {
  if constexpr (requires { TypeName<T>::Name(); }) {
    return TypeName<T>::Name();
  } else {
    return TypeName<T>::kName;
  }
}
// Scalars must come from YAML scalars and lists from sequences (yaml-cpp
// would happily turn a number into a one-character-list otherwise).
template <typename T>
bool Convert(const YAML::Node& n, T* out) {
  if constexpr (std::is_same_v<T, std::string> || std::is_arithmetic_v<T>) {
    if (!n.IsScalar()) return false;
  } else {
    if (!n.IsSequence()) return false;
  }
  try {
    *out = n.as<T>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

// A YAML scalar for a double in its shortest round-trip form ("0.1", not
// "0.10000000000000001"); .nan / .inf / -.inf for non-finite values.
YAML::Node YamlNumber(double value);

template <typename T>
YAML::Node ToYaml(const T& value) {
  if constexpr (std::is_same_v<T, double>) {
    return YamlNumber(value);
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (double v : value) out.push_back(YamlNumber(v));
    return out;
  } else {
    return YAML::Node(value);
  }
}
}  // namespace config_internal

template <typename T>
T ConfigReader::Get(const std::string& key, const T& default_value) {
  const YAML::Node n = Lookup(key);
  T value = default_value;
  if (n && !n.IsNull()) {
    if (!config_internal::Convert(n, &value)) BadType(key, config_internal::NameOf<T>());
  }
  if (!values_.count(key)) order_.push_back(key);
  values_[key] = config_internal::ToYaml(value);
  return value;
}

template <typename T>
T ConfigReader::Get(const std::string& key, const T& default_value, const T& min, const T& max) {
  static_assert(std::is_arithmetic_v<T>, "ranges are for numbers");
  const T value = Get<T>(key, default_value);
  if (!(value >= min && value <= max)) {
    YAML::Emitter lo, hi, v;
    lo << min;
    hi << max;
    v << value;
    throw InputError(Where(key) + "key '" + KeyName(key) + "' must be in [" + lo.c_str() + ", " +
                     hi.c_str() + "], got " + v.c_str());
  }
  return value;
}

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_CONFIG_H_
