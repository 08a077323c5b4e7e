// config_probe EXPERIMENT: the keys an experiment reads in a --quick run,
// as the experiment's own config code states them, for the sampled-config
// test (sample_configs.py). Prints one JSON object:
//
//   {"experiment": "line", "keys": [
//     {"key": "live.duration_s", "kind": "number", "default": "45",
//      "min": 0.1, "max": 1000000},
//     {"key": "encoding", "kind": "choice", "default": "sincos",
//      "choices": ["sincos", "single"]}, ...]}
//
// The keys and their --quick values are the effective config the experiment
// builds while reading its config (the shipped configs/<name>.yaml and its
// 'quick' map included), run only as far as ConfigReader::Finish(). Each
// key's type, range and choices come from the reader's own checks: a value
// the key cannot take (0.5 for an integer, 2147483647 or 1e300 outside a
// range, an unknown word for a choice) is set and the InputError it gives
// ("key 'k' must be in [lo, hi], got v", "key 'k': 'x' is not a training
// algorithm (valid: a, b)") is read. kind is bool, int, number,
// choice, string or list; min/max/choices are present when the reader checks
// them. Exit 2 with "config_probe: error: ..." when the experiment is
// unknown or its quick config does not read.
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/config.h"
#include "annloc/experiments/experiment.h"
#include "nlohmann/json.hpp"
#include "yaml-cpp/yaml.h"

namespace {

using annloc::ConfigChecked;
using annloc::ExperimentContext;
using annloc::InputError;

struct Outcome {
  std::optional<YAML::Node> effective;  // the config read without error
  std::string error;                    // the InputError otherwise
};

// Reads experiment 'name''s quick config with 'assignments' (key=value) over
// it, stopping after Finish().
Outcome Read(const std::string& name, const std::vector<std::string>& assignments) {
  const std::optional<annloc::ExperimentInfo> info = annloc::FindExperiment(name);
  if (!info) throw InputError("unknown experiment '" + name + "'");
  YAML::Node user;
  for (const std::string& a : assignments) annloc::ApplyOverride(user, a);
  ExperimentContext c;
  c.out_dir = "/nonexistent/config_probe";
  c.quick = true;
  c.threads = 1;
  c.config = annloc::MergeConfig(annloc::ShippedConfig(name, true), user);
  c.config_source = "--set";
  c.check_config_only = true;
  Outcome out;
  try {
    info->fn(c);
    out.error = "ran past reading its config";
  } catch (const ConfigChecked& done) {
    out.effective = done.effective;
  } catch (const InputError& e) {
    out.error = e.what();
  }
  return out;
}

void Flatten(const YAML::Node& n, const std::string& prefix,
             std::vector<std::pair<std::string, YAML::Node>>* leaves) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      Flatten(kv.second, prefix.empty() ? k : prefix + "." + k, leaves);
    }
  } else if (!prefix.empty()) {
    leaves->emplace_back(prefix, n);
  }
}

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

// The [lo, hi] of "key 'k' must be in [lo, hi]" in 'error', if it is about 'key'.
bool ParseRange(const std::string& error, const std::string& key, nlohmann::json* entry) {
  const std::string marker = "key '" + key + "' must be in [";
  const size_t at = error.find(marker);
  if (at == std::string::npos) return false;
  const size_t start = at + marker.size();
  const size_t comma = error.find(", ", start);
  const size_t close = error.find(']', start);
  if (comma == std::string::npos || close == std::string::npos || comma > close) return false;
  (*entry)["min"] = std::strtod(error.substr(start, comma - start).c_str(), nullptr);
  (*entry)["max"] = std::strtod(error.substr(comma + 2, close - comma - 2).c_str(), nullptr);
  return true;
}

nlohmann::json Probe(const std::string& name, const std::string& key, const YAML::Node& value) {
  nlohmann::json e = {{"key", key}};
  const auto error_of = [&](const std::string& v) { return Read(name, {key + "=" + v}).error; };
  if (value.IsSequence()) {
    e["kind"] = "list";
    nlohmann::json d = nlohmann::json::array();
    for (const auto& x : value) d.push_back(x.IsScalar() ? x.Scalar() : std::string());
    e["default"] = d;
    return e;
  }
  const std::string s = value.IsScalar() ? value.Scalar() : "";
  e["default"] = s;
  if (s == "true" || s == "false") {
    e["kind"] = "bool";
  } else if (IsNumber(s)) {
    const std::string half = error_of("0.5");
    const bool integer =
        half.find("key '" + key + "' must be an integer") != std::string::npos ||
        half.find("key '" + key + "' must be a non-negative integer") != std::string::npos;
    e["kind"] = integer ? "int" : "number";
    if (!integer && ParseRange(half, key, &e)) return e;
    for (const char* v : integer ? std::vector<const char*>{"2147483647", "-2147483647"}
                                 : std::vector<const char*>{"1e300", "-1e300"}) {
      if (ParseRange(error_of(v), key, &e)) return e;
    }
  } else {
    const std::string err = error_of("zz-not-a-choice");
    const std::string marker = "key '" + key + "' must be one of ";
    const size_t at = err.find(marker);
    // Names read by their own parsers: "key 'k': 'x' is not ... (valid: a, b)".
    const size_t named = err.find("key '" + key + "': ");
    const size_t valid = err.find("(valid: ");
    std::string list;
    if (at != std::string::npos) {
      list = err.substr(at + marker.size());
      list = list.substr(0, list.find(", got '"));
    } else if (named != std::string::npos && valid != std::string::npos) {
      list = err.substr(valid + 8);
      list = list.substr(0, list.find(')'));
    } else {
      e["kind"] = "string";
      return e;
    }
    e["kind"] = "choice";
    nlohmann::json choices = nlohmann::json::array();
    for (size_t p = 0; p <= list.size();) {
      const size_t q = std::min(list.find(", ", p), list.size());
      choices.push_back(list.substr(p, q - p));
      p = q + 2;
    }
    e["choices"] = choices;
  }
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: config_probe EXPERIMENT\n");
    return 2;
  }
  try {
    annloc::RegisterAllExperiments();
    const std::string name = argv[1];
    const Outcome base = Read(name, {});
    if (!base.effective) throw InputError(name + ": " + base.error);
    std::vector<std::pair<std::string, YAML::Node>> leaves;
    Flatten(*base.effective, "", &leaves);
    nlohmann::json keys = nlohmann::json::array();
    for (const auto& [key, value] : leaves) keys.push_back(Probe(name, key, value));
    std::printf("%s\n", nlohmann::json{{"experiment", name}, {"keys", keys}}.dump(1).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "config_probe: error: %s\n", e.what());
    return 2;
  }
}
