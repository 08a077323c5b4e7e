#include "annloc/experiments/network_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>

namespace annloc {

io::FigureFiles WriteTrainingCurves(const std::vector<NamedCurve>& curves, const std::string& title,
                                    const std::filesystem::path& png_path) {
  io::Figure f;
  f.title = title;
  f.x_label = "epoch";
  f.y_label = "MSE (FANN)";
  f.log_y = true;
  size_t longest = 0;
  for (const NamedCurve& c : curves) longest = std::max(longest, c.curve ? c.curve->size() : 0);
  std::vector<double> epoch(longest);
  for (size_t i = 0; i < longest; ++i) epoch[i] = static_cast<double>(i + 1);
  f.AddColumn("epoch", epoch);
  // Train curves dark, their test curves in the light shade of the same hue.
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  const char* light[] = {"#9ecae1", "#ff9896", "#98df8a", "#c5b0d5", "#ffbb78", "#c49c94"};
  for (size_t ci = 0; ci < curves.size(); ++ci) {
    const NamedCurve& c = curves[ci];
    if (!c.curve) continue;
    std::vector<double> tr, te;
    bool any_test = false;
    for (const nn::EpochStats& s : *c.curve) {
      tr.push_back(s.mse_fann > 0 ? s.mse_fann : std::numeric_limits<double>::quiet_NaN());
      te.push_back(s.test_mse_fann > 0 ? s.test_mse_fann
                                       : std::numeric_limits<double>::quiet_NaN());
      any_test |= std::isfinite(s.test_mse_fann);
    }
    const std::string color = colors[ci % 6];
    const std::string prefix = c.name.empty() ? "" : c.name + " ";
    io::Series s1{"epoch",
                  f.AddColumn(c.name + "_train", tr),
                  prefix + "train",
                  io::SeriesStyle::kLines,
                  color,
                  {}};
    f.series.push_back(s1);
    if (any_test) {
      io::Series s2{"epoch",         f.AddColumn(c.name + "_test", te),
                    prefix + "test", io::SeriesStyle::kLines,
                    light[ci % 6],   {}};
      f.series.push_back(s2);
    }
  }
  f.extra_commands.push_back("set grid");
  return io::WriteFigure(f, png_path);
}

// ---------------------------------------------------------------------------
// Network table

namespace {
// %.<digits>g, or %.<digits>f when 'fixed'.
std::string Fmt(double v, int digits = 4, bool fixed = false) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  if (fixed) {
    std::snprintf(b, sizeof b, "%.*f", digits, v);
  } else {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
  }
  return b;
}
}  // namespace

io::ReportTable NetworkInfoTable(const std::string& caption,
                                 const std::vector<NetworkInfo>& networks, bool print) {
  io::ReportTable t;
  t.caption = caption;
  t.header.push_back("parameter");
  for (const NetworkInfo& n : networks) t.header.push_back(n.name);
  auto row = [&](const std::string& name, const std::function<std::string(const NetworkInfo&)>& f) {
    std::vector<std::string> r{name};
    for (const NetworkInfo& n : networks) r.push_back(f(n));
    t.rows.push_back(std::move(r));
  };
  auto layer_text = [](const nn::Network& net) {
    std::string s;
    const auto sizes = net.layer_sizes();
    for (size_t i = 0; i < sizes.size(); ++i) s += (i ? "-" : "") + std::to_string(sizes[i]);
    return s;
  };
  row("layers", [](const NetworkInfo& n) { return std::to_string(n.network->num_layers()); });
  row("neurons per layer", [&](const NetworkInfo& n) { return layer_text(*n.network); });
  row("connections",
      [](const NetworkInfo& n) { return std::to_string(n.network->num_connections()); });
  auto act = [](const nn::Network& net, size_t layer) {
    const auto& l = net.layers()[layer];
    return std::string(nn::ActivationName(l.activation.at(0))) + " (s " +
           Fmt(l.steepness.at(0), 6) + ")";
  };
  row("hidden activation", [&](const NetworkInfo& n) {
    return n.network->layers().size() > 1 ? act(*n.network, 0) : std::string("-");
  });
  row("output activation",
      [&](const NetworkInfo& n) { return act(*n.network, n.network->layers().size() - 1); });
  row("input", [](const NetworkInfo& n) { return n.input.empty() ? "-" : n.input; });
  row("outputs", [](const NetworkInfo& n) { return n.outputs.empty() ? "-" : n.outputs; });
  row("training algorithm", [](const NetworkInfo& n) {
    if (!n.trained) return std::string("-");
    const nn::TrainerOptions& tr = n.trained->options.trainer;
    std::string a(nn::AlgorithmName(tr.algorithm));
    if (tr.algorithm == nn::Algorithm::kAdam) {
      char b[80];
      std::snprintf(b, sizeof b, " (rate %g, %s)", static_cast<double>(tr.adam_learning_rate),
                    tr.batch_size > 0 ? ("batches of " + std::to_string(tr.batch_size)).c_str()
                                      : "full batch");
      a += b;
    }
    return a;
  });
  row("error function", [](const NetworkInfo& n) {
    if (!n.trained) return std::string("-");
    return std::string(
        n.trained->options.trainer.error_function == nn::ErrorFunction::kTanh ? "tanh" : "linear");
  });
  row("weight init", [](const NetworkInfo& n) {
    if (!n.trained) return std::string("-");
    return std::string(n.trained->options.init == nn::WeightInit::kNguyenWidrow ? "Nguyen-Widrow"
                                                                                : "uniform");
  });
  row("epochs", [](const NetworkInfo& n) {
    return n.trained ? std::to_string(n.trained->epochs) : std::string("-");
  });
  row("training samples", [](const NetworkInfo& n) {
    return n.trained ? std::to_string(n.trained->train_size) : std::string("-");
  });
  row("test samples", [](const NetworkInfo& n) {
    return n.trained ? std::to_string(n.trained->test_size) : std::string("-");
  });
  row("final train MSE (FANN)", [](const NetworkInfo& n) {
    return n.trained && !n.trained->curve.empty() ? Fmt(n.trained->curve.back().mse_fann)
                                                  : std::string("-");
  });
  row("final test MSE (FANN)", [](const NetworkInfo& n) {
    return n.trained && !n.trained->curve.empty() ? Fmt(n.trained->curve.back().test_mse_fann)
                                                  : std::string("-");
  });
  row("training time (s)", [](const NetworkInfo& n) {
    return n.trained ? Fmt(n.trained->training_time_s, 2, true) : std::string("-");
  });
  row("weights (bytes)",
      [](const NetworkInfo& n) { return std::to_string(n.network->ByteSize()); });
  if (print) std::cout << caption << "\n" << io::MarkdownTable(t) << std::endl;
  return t;
}

}  // namespace annloc
