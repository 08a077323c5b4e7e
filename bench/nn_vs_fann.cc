// annloc's nn engine against libfann 2.2 on the reference problem:
// a 360-30-3 net, SIGMOID_SYMMETRIC hidden and output, 2000 random samples,
// the same initial weights (FANN-created, srand(1)) for both engines.
// For batch, RPROP, QuickProp, SARPROP and incremental training and for the
// single-sample forward pass it prints FANN's figure, annloc's with 1 and 2
// threads, and the ratios, in one table. The engines run interleaved in this
// process (FANN, annloc 1 thread, annloc 2 threads, per round), so the ratios
// compare the same machine conditions; with several rounds the median of
// each column is shown.
//
// Usage: nn_vs_fann [--quick] [--epochs N] [--rounds R]
//   --epochs N  epochs per timed run of the batch trainers (default 200, the
//               reference's); incremental uses N/4 (it is ~10x slower)
//   --rounds R  interleaved repetitions (default 1; --quick: 1)
//   --quick     20 epochs, for a smoke test
#include <floatfann.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "annloc/nn/fann_test_util.h"
#include "annloc/nn/trainer.h"

namespace {

using annloc::nn::Algorithm;
using annloc::nn::Network;
using annloc::nn::TrainData;
using annloc::nn::Trainer;
using annloc::nn::TrainerOptions;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double CpuGhz() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("cpu MHz", 0) == 0) return std::stod(line.substr(line.find(':') + 1)) / 1000;
  }
  return 2.1;
}

double LoadAverage() {
  std::ifstream f("/proc/loadavg");
  double l = -1;
  f >> l;
  return l;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::vector<double> fann, one, two;  // per round: epochs/s (or us/sample)
  double fann_mse = 0, one_mse = 0, two_mse = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int epochs = 200, rounds = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      epochs = 20;
    } else if (!std::strcmp(argv[i], "--epochs") && i + 1 < argc) {
      epochs = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: nn_vs_fann [--quick] [--epochs N] [--rounds R]\n");
      return 2;
    }
  }
  const unsigned kIn = 360, kHidden = 30, kOut = 3, kSamples = 2000;
  const int incr_epochs = std::max(1, epochs / 4);
  const TrainData data = annloc::nn::fann_test::RandomData(12345, kSamples, kIn, kOut);
  annloc::nn::fann_test::FannData fd(data);

  struct fann* base = fann_create_standard(3, kIn, kHidden, kOut);
  fann_set_activation_function_hidden(base, FANN_SIGMOID_SYMMETRIC);
  fann_set_activation_function_output(base, FANN_SIGMOID_SYMMETRIC);
  srand(1);
  fann_randomize_weights(base, -0.1f, 0.1f);
  const Network start = annloc::nn::fann_test::NetworkFromFann(base);

  // Useful FLOPs per sample and epoch: forward (2 per connection), slopes
  // (2 per connection) and the hidden-layer deltas (2 per non-bias weight of
  // the output layer); the input layer needs no deltas.
  const double conn = static_cast<double>(start.num_connections());
  const double flop_sample = 4.0 * conn + 2.0 * kHidden * kOut;
  const double flop_epoch = flop_sample * kSamples;
  const double ghz = CpuGhz();
  // Assumption: two 512-bit FMA ports per core (Sapphire Rapids class Xeon):
  // 2 ports x 16 floats x 2 FLOP x clock.
  const double peak = ghz * 64;
  std::printf("nn_vs_fann: net 360-30-3 (%.0f weights), %u samples, SIGMOID_SYMMETRIC both "
              "layers, same initial weights\n",
              conn, kSamples);
  std::printf("%d epochs per batch-trainer run, %d incremental, %d round(s); load average %.1f "
              "at start; %u hardware threads\n",
              epochs, incr_epochs, rounds, LoadAverage(), std::thread::hardware_concurrency());
  std::printf("peak assumed %.1f GFLOP/s per core (%.2f GHz x 2 FMA ports x 16 floats x 2); "
              "%.0f useful FLOP per sample-epoch\n\n",
              peak, ghz, flop_sample);

  struct Alg {
    const char* name;
    fann_train_enum fann_alg;
    Algorithm alg;
    int epochs;
  };
  const std::vector<Alg> algs = {
      {"batch", FANN_TRAIN_BATCH, Algorithm::kBatch, epochs},
      {"rprop", FANN_TRAIN_RPROP, Algorithm::kRprop, epochs},
      {"quickprop", FANN_TRAIN_QUICKPROP, Algorithm::kQuickprop, epochs},
      {"sarprop", FANN_TRAIN_SARPROP, Algorithm::kSarprop, epochs},
      {"incremental", FANN_TRAIN_INCREMENTAL, Algorithm::kIncremental, incr_epochs},
  };
  std::vector<Row> rows(algs.size() + 2);

  auto annloc_eps = [&](Algorithm alg, int threads, int n, double& mse) {
    TrainerOptions o;
    o.algorithm = alg;
    o.threads = threads;
    {
      Trainer warm(start, o);  // first touch of the code and buffers
      warm.TrainEpoch(data);
    }
    Trainer tr(start, o);
    const double t0 = Now();
    for (int e = 0; e < n; ++e) mse = tr.TrainEpoch(data).mse_fann;
    return n / (Now() - t0);
  };

  std::vector<float> in(kIn), out(kOut);
  const int fwd_reps = epochs >= 100 ? 20 : 5;
  for (int round = 0; round < rounds; ++round) {
    for (size_t a = 0; a < algs.size(); ++a) {
      const Alg& g = algs[a];
      struct fann* ann = fann_copy(base);
      fann_set_training_algorithm(ann, g.fann_alg);
      srand(7);  // SARPROP's rand()
      double t0 = Now();
      float mse = 0;
      for (int e = 0; e < g.epochs; ++e) mse = fann_train_epoch(ann, fd.d);
      rows[a].fann.push_back(g.epochs / (Now() - t0));
      rows[a].fann_mse = mse;
      fann_destroy(ann);
      rows[a].one.push_back(annloc_eps(g.alg, 1, g.epochs, rows[a].one_mse));
      if (g.alg != Algorithm::kIncremental) {
        rows[a].two.push_back(annloc_eps(g.alg, 2, g.epochs, rows[a].two_mse));
      }
    }
    // Single-sample forward pass (what a localizer does per scan): us/sample.
    {
      Row& r = rows[algs.size()];
      struct fann* fwd = fann_copy(base);
      float sink = 0;
      double t0 = Now();
      for (int rep = 0; rep < fwd_reps; ++rep) {
        for (unsigned i = 0; i < kSamples; ++i) {
          std::copy(data.input(i).begin(), data.input(i).end(), in.begin());
          sink += fann_run(fwd, in.data())[0];
        }
      }
      r.fann.push_back(1e6 * (Now() - t0) / (fwd_reps * kSamples));
      fann_destroy(fwd);
      for (unsigned i = 0; i < kSamples; ++i) start.Run(data.input(i), out);  // warm-up
      t0 = Now();
      for (int rep = 0; rep < fwd_reps; ++rep) {
        for (unsigned i = 0; i < kSamples; ++i) {
          start.Run(data.input(i), out);
          sink += out[0];
        }
      }
      r.one.push_back(1e6 * (Now() - t0) / (fwd_reps * kSamples));
      // Two threads calling Run() on the same const network: wall time per
      // sample over both threads' samples (throughput).
      std::vector<float> sinks(2, 0.0f);
      t0 = Now();
      std::vector<std::thread> th;
      for (int t = 0; t < 2; ++t) {
        th.emplace_back([&, t] {
          std::vector<float> o(kOut);
          for (int rep = 0; rep < fwd_reps; ++rep) {
            for (unsigned i = t; i < kSamples; i += 2) {
              start.Run(data.input(i), o);
              sinks[t] += o[0];
            }
          }
        });
      }
      for (auto& x : th) x.join();
      r.two.push_back(1e6 * (Now() - t0) / (fwd_reps * kSamples));
      if (sink + sinks[0] + sinks[1] == 12345.678f) std::printf(" ");
    }
    // Batch forward (RunBatch over all samples), annloc only: us/sample.
    {
      Row& r = rows[algs.size() + 1];
      std::vector<float> all(kSamples * kOut);
      start.RunBatch(data.inputs, kSamples, all);
      const double t0 = Now();
      for (int rep = 0; rep < fwd_reps; ++rep) start.RunBatch(data.inputs, kSamples, all);
      r.one.push_back(1e6 * (Now() - t0) / (fwd_reps * kSamples));
    }
  }

  std::printf("%-12s %12s %12s %7s %12s %7s %16s %16s\n", "trainer", "FANN ep/s", "annloc 1t",
              "x FANN", "annloc 2t", "x FANN", "GFLOP/s 1t (%pk)", "GFLOP/s 2t (%pk)");
  for (size_t a = 0; a < algs.size(); ++a) {
    const Row& r = rows[a];
    const double f = Median(r.fann), o = Median(r.one);
    const double fl = flop_epoch;  // incremental does the same work per sample
    char two[32] = "n/a", two_x[16] = "", two_g[32] = "";
    if (!r.two.empty()) {
      const double t = Median(r.two);
      std::snprintf(two, sizeof two, "%.1f", t);
      std::snprintf(two_x, sizeof two_x, "%.1f", t / f);
      std::snprintf(two_g, sizeof two_g, "%.1f (%.0f%%)", t * fl * 1e-9,
                    100 * t * fl * 1e-9 / (2 * peak));
    }
    char one_g[32];
    std::snprintf(one_g, sizeof one_g, "%.1f (%.0f%%)", o * fl * 1e-9,
                  100 * o * fl * 1e-9 / peak);
    std::printf("%-12s %12.1f %12.1f %7.1f %12s %7s %16s %16s\n", algs[a].name, f, o, o / f, two,
                two_x, one_g, two_g);
  }
  {
    const Row& r = rows[algs.size()];
    const double f = Median(r.fann), o = Median(r.one), t = Median(r.two);
    std::printf("%-12s %10.2fus %10.2fus %7.1f %10.2fus %7.1f %16s %16s\n", "forward", f, o,
                f / o, t, f / t, "(us per sample;", "2t = throughput)");
    std::printf("%-12s %12s %10.2fus %7.1f\n", "fwd batch", "-", Median(rows[algs.size() + 1].one),
                f / Median(rows[algs.size() + 1].one));
  }
  std::printf("\nsamples/s = epochs/s x %u. Final training MSE (FANN's, after the timed run):\n",
              kSamples);
  for (size_t a = 0; a < algs.size(); ++a) {
    std::printf("  %-12s FANN %.6f  annloc 1t %.6f", algs[a].name, rows[a].fann_mse,
                rows[a].one_mse);
    if (!rows[a].two.empty()) std::printf("  2t %.6f", rows[a].two_mse);
    std::printf("\n");
  }
  if (rounds > 1) {
    std::printf("\nper-round ratios (annloc 1t / FANN, 2t / FANN):\n");
    for (size_t a = 0; a < algs.size(); ++a) {
      std::printf("  %-12s", algs[a].name);
      for (int k = 0; k < rounds; ++k) {
        std::printf(" %.1f", rows[a].one[k] / rows[a].fann[k]);
        if (!rows[a].two.empty()) std::printf("/%.1f", rows[a].two[k] / rows[a].fann[k]);
      }
      std::printf("\n");
    }
  }
  std::printf("load average at end %.1f\n", LoadAverage());
  fann_destroy(base);
  return 0;
}
