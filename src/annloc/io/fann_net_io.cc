#include "annloc/io/fann_net_io.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <map>
#include <string_view>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/fann_data_io.h"

namespace annloc::io {
namespace {

struct Entry {
  std::string value;
  int line = 0;
  bool used = false;
};

class NetFile {
 public:
  NetFile(const std::string& text, std::string origin) : origin_(std::move(origin)) {
    size_t pos = 0;
    int line = 0;
    while (pos <= text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      std::string l = text.substr(pos, end - pos);
      ++line;
      pos = end + 1;
      while (!l.empty() && (l.back() == '\r' || l.back() == ' ' || l.back() == '\t')) l.pop_back();
      if (line == 1) {
        version_ = l;
        continue;
      }
      if (l.empty()) continue;
      const size_t eq = l.find('=');
      Require(eq != std::string::npos, At(line) + "expected 'key=value'");
      std::string key = l.substr(0, eq);
      while (!key.empty() && key.front() == ' ') key.erase(key.begin());
      Require(entries_.count(key) == 0, At(line) + "duplicate key '" + key + "'");
      entries_[key] = {l.substr(eq + 1), line, false};
      if (end == text.size()) break;
    }
  }
  const std::string& version() const { return version_; }
  std::string At(int line) const { return origin_ + ":" + std::to_string(line) + ": "; }
  bool Has(const std::string& key) const { return entries_.count(key) > 0; }
  Entry& Get(const std::string& key) {
    auto it = entries_.find(key);
    Require(it != entries_.end(), origin_ + ": missing key '" + key + "'");
    it->second.used = true;
    return it->second;
  }
  float Float(const std::string& key) {
    Entry& e = Get(key);
    auto v = Numbers<float>(e, key);
    Require(v.size() == 1, At(e.line) + key + ": expected one number");
    return v[0];
  }
  // A %.20e value that FANN keeps in fann_type: parsed as double (exact for
  // both builds' files).
  double Double(const std::string& key) {
    Entry& e = Get(key);
    auto v = Numbers<double>(e, key);
    Require(v.size() == 1, At(e.line) + key + ": expected one number");
    return v[0];
  }
  long Int(const std::string& key, long min, long max) {
    Entry& e = Get(key);
    auto v = Ints(e, key, min, max);
    Require(v.size() == 1, At(e.line) + key + ": expected one integer");
    return v[0];
  }
  // Whitespace-separated numbers, parsed directly in T (float fields like
  // libfann's fscanf("%f"), fann_type fields in double).
  template <typename T>
  std::vector<T> Numbers(Entry& e, const std::string& key) {
    std::vector<T> out;
    std::string_view s(e.value);
    while (true) {
      s = Trim(s);
      if (s.empty()) break;
      const size_t sp = s.find_first_of(" \t");
      out.push_back(ParseNumber<T>(s.substr(0, sp), e.line, key));
      if (sp == std::string_view::npos) break;
      s.remove_prefix(sp);
    }
    return out;
  }
  std::vector<long> Ints(Entry& e, const std::string& key, long min, long max) {
    std::vector<long> out;
    std::string_view s(e.value);
    while (true) {
      s = Trim(s);
      if (s.empty()) break;
      const size_t sp = s.find_first_of(" \t");
      out.push_back(ParseInt(s.substr(0, sp), e.line, key, min, max));
      if (sp == std::string_view::npos) break;
      s.remove_prefix(sp);
    }
    return out;
  }
  // "(a, b, c) (a, b, c) ..." with 'fields' numbers per group.
  std::vector<std::vector<std::string_view>> Groups(Entry& e, const std::string& key, int fields) {
    std::vector<std::vector<std::string_view>> out;
    std::string_view s(e.value);
    while (true) {
      s = Trim(s);
      if (s.empty()) break;
      Require(s.front() == '(',
              At(e.line) + key + ": expected '(' in group " + std::to_string(out.size() + 1));
      const size_t close = s.find(')');
      Require(close != std::string_view::npos,
              At(e.line) + key + ": unterminated group " + std::to_string(out.size() + 1));
      std::string_view inner = s.substr(1, close - 1);
      std::vector<std::string_view> g;
      while (true) {
        const size_t comma = inner.find(',');
        g.push_back(Trim(inner.substr(0, comma)));
        if (comma == std::string_view::npos) break;
        inner.remove_prefix(comma + 1);
      }
      Require(static_cast<int>(g.size()) == fields, At(e.line) + key + ": group " +
                                                        std::to_string(out.size() + 1) + " needs " +
                                                        std::to_string(fields) + " values");
      out.push_back(std::move(g));
      s.remove_prefix(close + 1);
    }
    return out;
  }
  template <typename T>
  T ParseNumber(std::string_view tok, int line, const std::string& key) const {
    if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
    T v = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    // The messages are built only on failure (one file holds ~10^4 numbers).
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size()) {
      throw InputError(At(line) + key + ": '" + std::string(tok.substr(0, 40)) +
                       "' is not a number");
    }
    if (!std::isfinite(v)) {
      throw InputError(At(line) + key + ": value " + std::string(tok) + " is not finite");
    }
    return v;
  }
  long ParseInt(std::string_view tok, int line, const std::string& key, long min, long max) const {
    long v = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size()) {
      throw InputError(At(line) + key + ": '" + std::string(tok.substr(0, 40)) +
                       "' is not an integer");
    }
    if (v < min || v > max) {
      throw InputError(At(line) + key + ": " + std::to_string(v) + " out of range [" +
                       std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    return v;
  }
  void CheckAllUsed() const {
    for (const auto& [k, e] : entries_) {
      Require(e.used, At(e.line) + "unknown key '" + k + "'");
    }
  }

 private:
  static std::string_view Trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
  }
  std::string origin_;
  std::string version_;
  std::map<std::string, Entry> entries_;
};

constexpr const char* kNeuronsKey =
    "neurons (num_inputs, activation_function, activation_steepness)";
constexpr const char* kConnectionsKey = "connections (connected_to_neuron, weight)";
constexpr long kMaxCount = 100000000L;
// annloc extension, written after the connections line (see the header).
constexpr const char* kSoftmaxKey = "annloc_output_activation";

void F6(std::string& s, float v) {
  char buf[400];
  auto r =
      std::to_chars(buf, buf + sizeof buf, static_cast<double>(v), std::chars_format::fixed, 6);
  s.append(buf, r.ptr);
}
// FANN's %.20e: exact for a float (what floatfann writes) and 21
// significant digits, more than enough to round-trip a double (doublefann).
void E20(std::string& s, double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, 20);
  s.append(buf, r.ptr);
}
void Line(std::string& s, const char* key, float v) {
  s += key;
  s += '=';
  F6(s, v);
  s += '\n';
}
void Line(std::string& s, const char* key, long v) {
  s += key;
  s += '=';
  s += std::to_string(v);
  s += '\n';
}
void LineE(std::string& s, const char* key, double v) {
  s += key;
  s += '=';
  E20(s, v);
  s += '\n';
}
void ListF6(std::string& s, const char* key, const std::vector<float>& v) {
  s += key;
  s += '=';
  for (float x : v) {
    F6(s, x);
    s += ' ';
  }
  s += '\n';
}

}  // namespace

namespace {

// The reader of both formats: FANN_FLO_2.x (fixed = false) and FANN_FIX_2.x
// (fixed = true: a decimal_point line, integer fann_type values, no scale
// lines).
nn::FannLayout ParseLayout(const std::string& text, const std::string& origin, bool fixed,
                           int* decimal_point) {
  NetFile f(text, origin);
  if (fixed) {
    Require(f.version() == "FANN_FIX_2.0" || f.version() == "FANN_FIX_2.1",
            f.At(1) + "not a FANN_FIX_2.0 fixed-point network file (first line '" +
                f.version().substr(0, 40) + "')");
    *decimal_point = static_cast<int>(f.Int("decimal_point", 0, 30));
  } else {
    if (f.version().rfind("FANN_FIX", 0) == 0) {
      throw InputError(f.At(1) + "fixed-point FANN network (" + f.version() + "), not a float one");
    }
    Require(f.version() == "FANN_FLO_2.1" || f.version() == "FANN_FLO_2.0",
            f.At(1) + "not a FANN_FLO_2.1 network file (first line '" + f.version().substr(0, 40) +
                "')");
  }
  nn::FannLayout l;
  nn::FannParams& p = l.params;
  const long num_layers = f.Int("num_layers", 2, 10000);
  p.learning_rate = f.Float("learning_rate");
  l.connection_rate = f.Float("connection_rate");
  l.network_type = static_cast<int>(f.Int("network_type", 0, 1));
  p.learning_momentum = f.Float("learning_momentum");
  p.training_algorithm = static_cast<int>(f.Int("training_algorithm", 0, 4));
  p.train_error_function = static_cast<int>(f.Int("train_error_function", 0, 1));
  p.train_stop_function = static_cast<int>(f.Int("train_stop_function", 0, 1));
  p.cascade_output_change_fraction = f.Float("cascade_output_change_fraction");
  p.quickprop_decay = f.Float("quickprop_decay");
  p.quickprop_mu = f.Float("quickprop_mu");
  p.rprop_increase_factor = f.Float("rprop_increase_factor");
  p.rprop_decrease_factor = f.Float("rprop_decrease_factor");
  p.rprop_delta_min = f.Float("rprop_delta_min");
  p.rprop_delta_max = f.Float("rprop_delta_max");
  p.rprop_delta_zero = f.Float("rprop_delta_zero");
  p.cascade_output_stagnation_epochs =
      static_cast<int>(f.Int("cascade_output_stagnation_epochs", 0, kMaxCount));
  p.cascade_candidate_change_fraction = f.Float("cascade_candidate_change_fraction");
  p.cascade_candidate_stagnation_epochs =
      static_cast<int>(f.Int("cascade_candidate_stagnation_epochs", 0, kMaxCount));
  p.cascade_max_out_epochs = static_cast<int>(f.Int("cascade_max_out_epochs", 0, kMaxCount));
  if (f.Has("cascade_min_out_epochs"))
    p.cascade_min_out_epochs = static_cast<int>(f.Int("cascade_min_out_epochs", 0, kMaxCount));
  p.cascade_max_cand_epochs = static_cast<int>(f.Int("cascade_max_cand_epochs", 0, kMaxCount));
  if (f.Has("cascade_min_cand_epochs"))
    p.cascade_min_cand_epochs = static_cast<int>(f.Int("cascade_min_cand_epochs", 0, kMaxCount));
  p.cascade_num_candidate_groups =
      static_cast<int>(f.Int("cascade_num_candidate_groups", 0, kMaxCount));
  p.bit_fail_limit = f.Double("bit_fail_limit");
  p.cascade_candidate_limit = f.Double("cascade_candidate_limit");
  p.cascade_weight_multiplier = f.Double("cascade_weight_multiplier");
  {
    const long n = f.Int("cascade_activation_functions_count", 0, 10000);
    nn::FannParams defaults;
    auto& e = f.Get("cascade_activation_functions");
    auto v = f.Ints(e, "cascade_activation_functions", 0, nn::kNumFann22Activations + 1);
    Require(
        static_cast<long>(v.size()) == n,
        f.At(e.line) + "cascade_activation_functions: expected " + std::to_string(n) + " values");
    p.cascade_activation_functions.assign(v.begin(), v.end());
  }
  {
    const long n = f.Int("cascade_activation_steepnesses_count", 0, 10000);
    auto& e = f.Get("cascade_activation_steepnesses");
    auto v = f.Numbers<double>(e, "cascade_activation_steepnesses");
    Require(
        static_cast<long>(v.size()) == n,
        f.At(e.line) + "cascade_activation_steepnesses: expected " + std::to_string(n) + " values");
    p.cascade_activation_steepnesses = v;
  }
  {
    auto& e = f.Get("layer_sizes");
    auto v = f.Ints(e, "layer_sizes", 1, 1000001);
    Require(static_cast<long>(v.size()) == num_layers,
            f.At(e.line) + "layer_sizes: expected " + std::to_string(num_layers) +
                " sizes (num_layers), got " + std::to_string(v.size()));
    l.layer_sizes.assign(v.begin(), v.end());
  }
  l.scale_included = !fixed && f.Has("scale_included") && f.Int("scale_included", 0, 1) == 1;
  if (l.scale_included) {
    auto get = [&](const char* key, std::vector<float>& dst) {
      auto& e = f.Get(key);
      dst = f.Numbers<float>(e, key);  // %f values, float in both FANN builds
    };
    get("scale_mean_in", l.scaling.input.mean);
    get("scale_deviation_in", l.scaling.input.deviation);
    get("scale_new_min_in", l.scaling.input.new_min);
    get("scale_factor_in", l.scaling.input.factor);
    get("scale_mean_out", l.scaling.output.mean);
    get("scale_deviation_out", l.scaling.output.deviation);
    get("scale_new_min_out", l.scaling.output.new_min);
    get("scale_factor_out", l.scaling.output.factor);
  }
  {
    auto& e = f.Get(kNeuronsKey);
    l.neurons_line = e.line;
    for (const auto& g : f.Groups(e, "neurons", 3)) {
      nn::FannNeuron n;
      n.num_inputs = static_cast<int>(f.ParseInt(g[0], e.line, "neurons", 0, kMaxCount));
      n.activation = static_cast<int>(f.ParseInt(g[1], e.line, "neurons", 0, 1000));
      n.steepness = f.ParseNumber<double>(g[2], e.line, "neurons");
      l.neurons.push_back(n);
    }
  }
  {
    auto& e = f.Get(kConnectionsKey);
    l.connections_line = e.line;
    for (const auto& g : f.Groups(e, "connections", 2)) {
      nn::FannConnection c;
      c.from = static_cast<int>(f.ParseInt(g[0], e.line, "connections", 0, kMaxCount));
      c.weight = f.ParseNumber<double>(g[1], e.line, "connections");
      l.connections.push_back(c);
    }
  }
  if (f.Has(kSoftmaxKey)) {
    auto& e = f.Get(kSoftmaxKey);
    std::string_view v(e.value);
    while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
    Require(v == "SOFTMAX", f.At(e.line) + kSoftmaxKey + ": only SOFTMAX is supported, got '" +
                                std::string(v.substr(0, 40)) + "'");
    l.softmax_output = true;
  }
  f.CheckAllUsed();
  return l;
}

}  // namespace

nn::FannLayout ParseFannLayout(const std::string& text, const std::string& origin) {
  return ParseLayout(text, origin, false, nullptr);
}

bool IsFixedFannNet(const std::string& text) { return text.rfind("FANN_FIX", 0) == 0; }

nn::FixedNetwork ParseFixedFannNet(const std::string& text, const std::string& origin) {
  nn::FixedNetwork net;
  net.layout = ParseLayout(text, origin, true, &net.decimal_point);
  return net;
}

template <typename T>
nn::BasicNetwork<T> ParseFannNet(const std::string& text, const std::string& origin) {
  const nn::FannLayout layout = ParseFannLayout(text, origin);
  for (const auto& n : layout.neurons) {
    Require(n.activation < nn::kNumFann22Activations + 2,
            origin + ":" + std::to_string(layout.neurons_line) + ": activation function " +
                std::to_string(n.activation) + " is not a FANN activation");
  }
  return nn::BasicNetwork<T>::FromFannLayout(layout, origin);
}

template <typename T>
nn::BasicNetwork<T> ReadFannNet(const std::filesystem::path& path) {
  return ParseFannNet<T>(ReadFile(path), path.string());
}

namespace {

// A fixed-point fann_type value as FANN prints it ("%u" of an int).
std::string FixedU(double v) {
  return std::to_string(static_cast<uint32_t>(static_cast<int32_t>(static_cast<int64_t>(v))));
}

// decimal_point < 0: a FANN_FLO_2.1 file; otherwise FANN_FIX_2.0 with the
// fann_type values as integers (what fann_save_to_fixed writes).
std::string FormatLayout(const nn::FannLayout& l, int decimal_point) {
  const bool fixed = decimal_point >= 0;
  const nn::FannParams& p = l.params;
  std::string s = fixed ? "FANN_FIX_2.0\n" : "FANN_FLO_2.1\n";
  if (fixed) Line(s, "decimal_point", static_cast<long>(decimal_point));
  Line(s, "num_layers", static_cast<long>(l.layer_sizes.size()));
  Line(s, "learning_rate", p.learning_rate);
  Line(s, "connection_rate", l.connection_rate);
  Line(s, "network_type", static_cast<long>(l.network_type));
  Line(s, "learning_momentum", p.learning_momentum);
  Line(s, "training_algorithm", static_cast<long>(p.training_algorithm));
  Line(s, "train_error_function", static_cast<long>(p.train_error_function));
  Line(s, "train_stop_function", static_cast<long>(p.train_stop_function));
  Line(s, "cascade_output_change_fraction", p.cascade_output_change_fraction);
  Line(s, "quickprop_decay", p.quickprop_decay);
  Line(s, "quickprop_mu", p.quickprop_mu);
  Line(s, "rprop_increase_factor", p.rprop_increase_factor);
  Line(s, "rprop_decrease_factor", p.rprop_decrease_factor);
  Line(s, "rprop_delta_min", p.rprop_delta_min);
  Line(s, "rprop_delta_max", p.rprop_delta_max);
  Line(s, "rprop_delta_zero", p.rprop_delta_zero);
  Line(s, "cascade_output_stagnation_epochs",
       static_cast<long>(p.cascade_output_stagnation_epochs));
  Line(s, "cascade_candidate_change_fraction", p.cascade_candidate_change_fraction);
  Line(s, "cascade_candidate_stagnation_epochs",
       static_cast<long>(p.cascade_candidate_stagnation_epochs));
  Line(s, "cascade_max_out_epochs", static_cast<long>(p.cascade_max_out_epochs));
  Line(s, "cascade_min_out_epochs", static_cast<long>(p.cascade_min_out_epochs));
  Line(s, "cascade_max_cand_epochs", static_cast<long>(p.cascade_max_cand_epochs));
  Line(s, "cascade_min_cand_epochs", static_cast<long>(p.cascade_min_cand_epochs));
  Line(s, "cascade_num_candidate_groups", static_cast<long>(p.cascade_num_candidate_groups));
  if (fixed) {
    s += "bit_fail_limit=" + FixedU(p.bit_fail_limit) + "\n";
    s += "cascade_candidate_limit=" + FixedU(p.cascade_candidate_limit) + "\n";
    s += "cascade_weight_multiplier=" + FixedU(p.cascade_weight_multiplier) + "\n";
  } else {
    LineE(s, "bit_fail_limit", p.bit_fail_limit);
    LineE(s, "cascade_candidate_limit", p.cascade_candidate_limit);
    LineE(s, "cascade_weight_multiplier", p.cascade_weight_multiplier);
  }
  Line(s, "cascade_activation_functions_count",
       static_cast<long>(p.cascade_activation_functions.size()));
  s += "cascade_activation_functions=";
  for (int a : p.cascade_activation_functions) {
    s += std::to_string(a);
    s += ' ';
  }
  s += '\n';
  Line(s, "cascade_activation_steepnesses_count",
       static_cast<long>(p.cascade_activation_steepnesses.size()));
  s += "cascade_activation_steepnesses=";
  for (double v : p.cascade_activation_steepnesses) {
    if (fixed) {
      s += FixedU(v);
    } else {
      E20(s, v);
    }
    s += ' ';
  }
  s += '\n';
  s += "layer_sizes=";
  for (int n : l.layer_sizes) {
    s += std::to_string(n);
    s += ' ';
  }
  s += '\n';
  if (!fixed) Line(s, "scale_included", static_cast<long>(l.scale_included ? 1 : 0));
  if (!fixed && l.scale_included) {
    ListF6(s, "scale_mean_in", l.scaling.input.mean);
    ListF6(s, "scale_deviation_in", l.scaling.input.deviation);
    ListF6(s, "scale_new_min_in", l.scaling.input.new_min);
    ListF6(s, "scale_factor_in", l.scaling.input.factor);
    ListF6(s, "scale_mean_out", l.scaling.output.mean);
    ListF6(s, "scale_deviation_out", l.scaling.output.deviation);
    ListF6(s, "scale_new_min_out", l.scaling.output.new_min);
    ListF6(s, "scale_factor_out", l.scaling.output.factor);
  }
  s += kNeuronsKey;
  s += '=';
  for (const auto& n : l.neurons) {
    s += '(';
    s += std::to_string(n.num_inputs);
    s += ", ";
    s += std::to_string(n.activation);
    s += ", ";
    if (fixed) {
      s += FixedU(n.steepness);
    } else {
      E20(s, n.steepness);
    }
    s += ") ";
  }
  s += '\n';
  s += kConnectionsKey;
  s += '=';
  for (const auto& c : l.connections) {
    s += '(';
    s += std::to_string(c.from);
    s += ", ";
    if (fixed) {
      s += std::to_string(static_cast<int32_t>(static_cast<int64_t>(c.weight)));
    } else {
      E20(s, c.weight);
    }
    s += ") ";
  }
  s += '\n';
  if (l.softmax_output && !fixed) {
    s += kSoftmaxKey;
    s += "=SOFTMAX\n";
  }
  return s;
}

}  // namespace

std::string FormatFannLayout(const nn::FannLayout& l) { return FormatLayout(l, -1); }

std::string FormatFixedFannNet(const nn::FixedNetwork& net) {
  return FormatLayout(net.layout, net.decimal_point);
}

template <typename T>
std::string FormatFannNet(const nn::BasicNetwork<T>& net) {
  const auto& layers = net.layers();
  for (size_t li = 0; li < layers.size(); ++li) {
    for (nn::Activation a : layers[li].activation) {
      Require(a != nn::Activation::kSoftmax || (li + 1 == layers.size() && layers[li].uniform),
              "SOFTMAX is only saved for a whole output layer with one steepness");
    }
  }
  return FormatFannLayout(net.ToFannLayout());
}

template <typename T>
void WriteFannNet(const std::filesystem::path& path, const nn::BasicNetwork<T>& net) {
  WriteFileAtomic(path, FormatFannNet(net));
}

std::string FormatFixedFannData(const nn::FixedData& d) {
  std::string s = std::to_string(d.size()) + " " + std::to_string(d.num_inputs) + " " +
                  std::to_string(d.num_outputs) + "\n";
  for (size_t i = 0; i < d.size(); ++i) {
    for (int32_t v : d.input(i)) s += std::to_string(v) + " ";
    s += '\n';
    for (int32_t v : d.output(i)) s += std::to_string(v) + " ";
    s += '\n';
  }
  return s;
}

nn::FixedData ParseFixedFannData(const std::string& text, const std::string& origin) {
  // Integers up to 2^31 are exact in double; FANN's reader takes "%d".
  const nn::TrainDataD d = ParseFannData<double>(text, origin);
  nn::FixedData f;
  f.num_inputs = d.num_inputs;
  f.num_outputs = d.num_outputs;
  auto convert = [&](const std::vector<double>& src, std::vector<int32_t>& dst, const char* what,
                     int width) {
    for (size_t i = 0; i < src.size(); ++i) {
      const double v = src[i];
      Require(v == std::floor(v) && v >= INT32_MIN && v <= INT32_MAX,
              origin + ": " + what + " " + std::to_string(i % width) + " of pair " +
                  std::to_string(i / width + 1) +
                  " is not a 32-bit integer (fixed-point data holds integers)");
      dst.push_back(static_cast<int32_t>(v));
    }
  };
  convert(d.inputs, f.inputs, "input", std::max(1, d.num_inputs));
  convert(d.outputs, f.outputs, "output", std::max(1, d.num_outputs));
  return f;
}

template nn::Network ParseFannNet<float>(const std::string&, const std::string&);
template nn::NetworkD ParseFannNet<double>(const std::string&, const std::string&);
template nn::Network ReadFannNet<float>(const std::filesystem::path&);
template nn::NetworkD ReadFannNet<double>(const std::filesystem::path&);
template std::string FormatFannNet(const nn::Network&);
template std::string FormatFannNet(const nn::NetworkD&);
template void WriteFannNet(const std::filesystem::path&, const nn::Network&);
template void WriteFannNet(const std::filesystem::path&, const nn::NetworkD&);

}  // namespace annloc::io
