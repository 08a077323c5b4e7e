// annloc's nn engine against libfann 2.2 on the reference problem:
// a 360-30-3 net, SIGMOID_SYMMETRIC hidden and output, 2000 random samples,
// the same initial weights (FANN-created, srand(1)) for both engines.
// For batch, RPROP, QuickProp, SARPROP and incremental training and for the
// single-sample forward pass it prints FANN's figure, annloc's with 1 and 2
// threads, and the ratios, in one table. The engines run interleaved in this
// process (FANN, annloc 1 thread, annloc 2 threads, per round), so the ratios
// compare the same machine conditions; with several rounds the median of
// each column is shown. The forward pass alternates the engines every 2000
// samples and shows the median time per sample.
//
// The fraction of peak is against this core's measured peak: 12 independent
// chains of multiply-adds on the widest SIMD packet (Eigen's packet for the
// build's -march, e.g. 16 floats with AVX-512), run for ~0.3 s before and
// after the trainers (best of three 0.1 s runs each; the higher of the two
// is the peak, as other load can only lower it). Double-precision rows (the
// network and data converted exactly) show the cost of --precision double
// against the double peak (half the float one); FANN's figure there is still
// the float library's.
//
// Usage: nn_vs_fann [--quick] [--epochs N] [--rounds R]
//   --epochs N  epochs per timed run of the batch trainers (default 200, the
//               reference's); incremental uses N/4 (it is ~10x slower)
//   --rounds R  interleaved repetitions (default 1; --quick: 1)
//   --quick     20 epochs, for a smoke test
// Timing: libfann and annloc on one thread in CPU time of the thread, annloc
// on two threads in wall time.
#include <floatfann.h>

#include <Eigen/Core>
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
#include "bench/bench_util.h"

namespace {

using annloc::bench::CpuNow;
using annloc::bench::LoadAverage;
using annloc::bench::Median;
using annloc::bench::Now;

using annloc::nn::Algorithm;
using annloc::nn::Network;
using annloc::nn::NetworkD;
using annloc::nn::TrainData;
using annloc::nn::TrainDataD;
using annloc::nn::Trainer;
using annloc::nn::TrainerD;
using annloc::nn::TrainerOptions;

// Eigen's packet types carry alignment attributes that GCC warns about as
// template arguments (harmless here).
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"
#endif
// Measured single-core peak in GFLOP/s: 12 independent chains a = a * m + c
// of the widest float packet (enough chains to cover the FMA latency of
// every x86 core with 2 FMA ports), best of three runs of 'seconds' / 3.
// 'width' receives the packet width in floats.
double MeasuredPeakGflops(double seconds, int& width) {
  namespace ei = Eigen::internal;
  using P = ei::packet_traits<float>::type;
  width = ei::unpacket_traits<P>::size;
  double best = 0;
  float sink = 0;
  for (int run = 0; run < 3; ++run) {
    const P m = ei::pset1<P>(0.999999f), c = ei::pset1<P>(1e-7f);
    P a0 = ei::pset1<P>(0.1f), a1 = ei::pset1<P>(0.2f), a2 = ei::pset1<P>(0.3f);
    P a3 = ei::pset1<P>(0.4f), a4 = ei::pset1<P>(0.5f), a5 = ei::pset1<P>(0.6f);
    P a6 = ei::pset1<P>(0.7f), a7 = ei::pset1<P>(0.8f), a8 = ei::pset1<P>(0.9f);
    P a9 = ei::pset1<P>(1.0f), a10 = ei::pset1<P>(1.1f), a11 = ei::pset1<P>(1.2f);
    long iters = 0;
    const double t0 = Now();
    double t = 0;
    do {
      for (int k = 0; k < 4096; ++k) {
        a0 = ei::pmadd(a0, m, c);
        a1 = ei::pmadd(a1, m, c);
        a2 = ei::pmadd(a2, m, c);
        a3 = ei::pmadd(a3, m, c);
        a4 = ei::pmadd(a4, m, c);
        a5 = ei::pmadd(a5, m, c);
        a6 = ei::pmadd(a6, m, c);
        a7 = ei::pmadd(a7, m, c);
        a8 = ei::pmadd(a8, m, c);
        a9 = ei::pmadd(a9, m, c);
        a10 = ei::pmadd(a10, m, c);
        a11 = ei::pmadd(a11, m, c);
      }
      iters += 4096;
    } while ((t = Now() - t0) < seconds / 3);
    const P sum = ei::padd(ei::padd(ei::padd(ei::padd(a0, a1), ei::padd(a2, a3)),
                                    ei::padd(ei::padd(a4, a5), ei::padd(a6, a7))),
                           ei::padd(ei::padd(a8, a9), ei::padd(a10, a11)));
    sink += ei::predux(sum);
    best = std::max(best, static_cast<double>(iters) * 12 * width * 2 / t * 1e-9);
  }
  if (sink == 1.2345f) std::printf(" ");  // keeps the chains alive
  return best;
}
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

struct Row {
  std::vector<double> fann, one, two;  // per round: epochs/s (or us/sample)
  double fann_mse = 0, one_mse = 0, two_mse = 0;
};

// Epochs/s of an annloc trainer (float or double) from 'start'.
template <typename Tr, typename Net, typename Data>
double AnnlocEpochsPerSecond(const Net& start, const Data& data, Algorithm alg, int threads, int n,
                             double& mse) {
  TrainerOptions o;
  o.algorithm = alg;
  o.threads = threads;
  {
    Tr warm(start, o);  // first touch of the code and buffers
    warm.TrainEpoch(data);
  }
  Tr tr(start, o);
  // One thread: CPU time of this thread (the peer's measure too); more:
  // the wall time the user waits.
  const auto clock = threads == 1 ? CpuNow : Now;
  const double t0 = clock();
  for (int e = 0; e < n; ++e) mse = tr.TrainEpoch(data).mse_fann;
  return n / (clock() - t0);
}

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
  const TrainDataD data_d = data.Cast<double>();
  annloc::nn::fann_test::FannData fd(data);

  struct fann* base = fann_create_standard(3, kIn, kHidden, kOut);
  fann_set_activation_function_hidden(base, FANN_SIGMOID_SYMMETRIC);
  fann_set_activation_function_output(base, FANN_SIGMOID_SYMMETRIC);
  srand(1);
  fann_randomize_weights(base, -0.1f, 0.1f);
  const Network start = annloc::nn::fann_test::NetworkFromFann(base);
  const NetworkD start_d = start.Cast<double>();

  // Useful FLOPs per sample and epoch: forward (2 per connection), slopes
  // (2 per connection) and the hidden-layer deltas (2 per non-bias weight of
  // the output layer); the input layer needs no deltas.
  const double conn = static_cast<double>(start.num_connections());
  const double flop_sample = 4.0 * conn + 2.0 * kHidden * kOut;
  const double flop_epoch = flop_sample * kSamples;
  std::printf(
      "nn_vs_fann: net 360-30-3 (%.0f weights), %u samples, SIGMOID_SYMMETRIC "
      "both "
      "layers, same initial weights\n",
      conn, kSamples);
  std::printf(
      "%d epochs per batch-trainer run, %d incremental, %d round(s); load "
      "average %.1f "
      "at start; %u hardware threads\n",
      epochs, incr_epochs, rounds, LoadAverage(), std::thread::hardware_concurrency());
  int width = 0;
  const double peak_start = MeasuredPeakGflops(0.3, width);
  std::printf(
      "%.0f useful FLOP per sample-epoch; FMA peak loop at start %.1f "
      "GFLOP/s\n\n",
      flop_sample, peak_start);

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
  // Rows: the trainers, then rprop in double, forward, forward double, batch
  // forward.
  std::vector<Row> rows(algs.size() + 4);
  const size_t kRpropD = algs.size(), kFwd = algs.size() + 1, kFwdD = algs.size() + 2,
               kFwdBatch = algs.size() + 3;

  auto annloc_eps = [&](Algorithm alg, int threads, int n, double& mse) {
    return AnnlocEpochsPerSecond<Trainer>(start, data, alg, threads, n, mse);
  };

  std::vector<float> in(kIn), out(kOut);
  const int fwd_reps = epochs >= 100 ? 20 : 5;
  for (int round = 0; round < rounds; ++round) {
    for (size_t a = 0; a < algs.size(); ++a) {
      const Alg& g = algs[a];
      struct fann* ann = fann_copy(base);
      fann_set_training_algorithm(ann, g.fann_alg);
      srand(7);              // SARPROP's rand()
      double t0 = CpuNow();  // libfann uses this one thread
      float mse = 0;
      for (int e = 0; e < g.epochs; ++e) mse = fann_train_epoch(ann, fd.d);
      rows[a].fann.push_back(g.epochs / (CpuNow() - t0));
      rows[a].fann_mse = mse;
      fann_destroy(ann);
      rows[a].one.push_back(annloc_eps(g.alg, 1, g.epochs, rows[a].one_mse));
      if (g.alg != Algorithm::kIncremental) {
        rows[a].two.push_back(annloc_eps(g.alg, 2, g.epochs, rows[a].two_mse));
      }
      if (g.alg == Algorithm::kRprop) {  // the same in double precision
        Row& d = rows[kRpropD];
        d.fann.push_back(rows[a].fann.back());
        d.fann_mse = rows[a].fann_mse;
        d.one.push_back(
            AnnlocEpochsPerSecond<TrainerD>(start_d, data_d, g.alg, 1, g.epochs, d.one_mse));
        d.two.push_back(
            AnnlocEpochsPerSecond<TrainerD>(start_d, data_d, g.alg, 2, g.epochs, d.two_mse));
      }
    }
    // Single-sample forward pass (what a localizer does per scan): us/sample,
    // FANN and annloc alternating every kSamples samples; median per engine.
    {
      Row& r = rows[kFwd];
      struct fann* fwd = fann_copy(base);
      std::vector<double> tf, ta, td;
      std::vector<double> in_d(kIn), out_d(kOut);
      float sink = 0;
      for (unsigned i = 0; i < kSamples; ++i) start.Run(data.input(i), out);  // warm-up
      for (unsigned i = 0; i < kSamples; ++i) start_d.Run(data_d.input(i), out_d);
      for (int rep = 0; rep < 4 * fwd_reps; ++rep) {
        double t0 = Now();
        for (unsigned i = 0; i < kSamples; ++i) {
          std::copy(data.input(i).begin(), data.input(i).end(), in.begin());
          sink += fann_run(fwd, in.data())[0];
        }
        tf.push_back(1e6 * (Now() - t0) / kSamples);
        t0 = Now();
        for (unsigned i = 0; i < kSamples; ++i) {
          start.Run(data.input(i), out);
          sink += out[0];
        }
        ta.push_back(1e6 * (Now() - t0) / kSamples);
        t0 = Now();
        for (unsigned i = 0; i < kSamples; ++i) {
          start_d.Run(data_d.input(i), out_d);
          sink += static_cast<float>(out_d[0]);
        }
        td.push_back(1e6 * (Now() - t0) / kSamples);
      }
      fann_destroy(fwd);
      r.fann.push_back(Median(tf));
      r.one.push_back(Median(ta));
      rows[kFwdD].fann.push_back(Median(tf));
      rows[kFwdD].one.push_back(Median(td));
      // Two threads calling Run() on the same const network: wall time per
      // sample over both threads' samples (throughput).
      std::vector<float> sinks(2, 0.0f);
      const double t0 = Now();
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
      Row& r = rows[kFwdBatch];
      std::vector<float> all(kSamples * kOut);
      start.RunBatch(data.inputs, kSamples, all);
      const double t0 = Now();
      for (int rep = 0; rep < fwd_reps; ++rep) start.RunBatch(data.inputs, kSamples, all);
      r.one.push_back(1e6 * (Now() - t0) / (fwd_reps * kSamples));
    }
  }

  // The peak loop again after the runs; the higher figure is the peak (the
  // lower one saw other load).
  const double peak = std::max(peak_start, MeasuredPeakGflops(0.3, width));
  std::printf(
      "measured peak GFLOP/s per core: %.1f (12 independent %d-float FMA "
      "chains, best of "
      "start and end; = %.2f GHz x %d FLOP/cycle with 2 FMA ports)\n\n",
      peak, width, peak / (4.0 * width), 4 * width);
  std::printf("%-12s %12s %12s %7s %12s %7s %16s %16s\n", "trainer", "FANN ep/s", "annloc 1t",
              "x FANN", "annloc 2t", "x FANN", "GFLOP/s 1t (%pk)", "GFLOP/s 2t (%pk)");
  // Rows 0..algs.size()-1: the float trainers; then rprop in double, whose
  // percentages are of the double peak (half the float one: same FMA
  // throughput, half the lanes).
  for (size_t a = 0; a <= algs.size(); ++a) {
    const Row& r = rows[a];
    const bool dbl = a == kRpropD;
    const double pk = dbl ? peak / 2 : peak;
    const double f = Median(r.fann), o = Median(r.one);
    const double fl = flop_epoch;  // incremental does the same work per sample
    char two[32] = "n/a", two_x[16] = "", two_g[32] = "";
    if (!r.two.empty()) {
      const double t = Median(r.two);
      std::snprintf(two, sizeof two, "%.1f", t);
      std::snprintf(two_x, sizeof two_x, "%.1f", t / f);
      std::snprintf(two_g, sizeof two_g, "%.1f (%.0f%%)", t * fl * 1e-9,
                    100 * t * fl * 1e-9 / (2 * pk));
    }
    char one_g[32];
    std::snprintf(one_g, sizeof one_g, "%.1f (%.0f%%)", o * fl * 1e-9, 100 * o * fl * 1e-9 / pk);
    std::printf("%-12s %12.1f %12.1f %7.1f %12s %7s %16s %16s\n",
                dbl ? "rprop double" : algs[a].name, f, o, o / f, two, two_x, one_g, two_g);
  }
  {
    const Row& r = rows[kFwd];
    const double f = Median(r.fann), o = Median(r.one), t = Median(r.two);
    std::printf("%-12s %10.2fus %10.2fus %7.1f %10.2fus %7.1f %16s %16s\n", "forward", f, o, f / o,
                t, f / t, "(us per sample;", "2t = throughput)");
    const double d = Median(rows[kFwdD].one), b = Median(rows[kFwdBatch].one);
    std::printf("%-12s %12s %10.2fus %7.1f\n", "fwd double", "-", d, f / d);
    std::printf("%-12s %12s %10.2fus %7.1f\n", "fwd batch", "-", b, f / b);
  }
  std::printf(
      "(rprop double and fwd double: annloc in double precision against FANN's "
      "float "
      "library)\n");
  std::printf(
      "\nsamples/s = epochs/s x %u. Final training MSE (FANN's, after the "
      "timed run):\n",
      kSamples);
  for (size_t a = 0; a <= algs.size(); ++a) {
    std::printf("  %-12s FANN %.6f  annloc 1t %.6f", a == kRpropD ? "rprop double" : algs[a].name,
                rows[a].fann_mse, rows[a].one_mse);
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
  // The ratios bench/run.sh collects: steady-state RPROP epochs and the
  // single-scan forward pass.
  {
    const Row& r = rows[1];
    const double f = Median(r.fann), o = Median(r.one), t = Median(r.two);
    std::printf(
        "ratio: annloc/FANN | RPROP epochs/s, 360-30-3 x %u, steady state, 1 thread | %.1f | "
        "%.1f | %.1f\n",
        kSamples, o, f, o / f);
    std::printf(
        "ratio: annloc/FANN | RPROP epochs/s, 360-30-3 x %u, steady state, 2 threads (annloc wall "
        "time, FANN CPU time: meaningful on an idle machine) | %.1f "
        "| %.1f | %.1f\n",
        kSamples, t, f, t / f);
    const Row& w = rows[kFwd];
    const double fw = Median(w.fann), aw = Median(w.one);
    std::printf(
        "ratio: annloc/FANN | forward pass of one scan, 360-30-3 (fann_run) | %.3f us | "
        "%.3f us | %.1f\n",
        aw, fw, fw / aw);
  }
  std::printf("load average at end %.1f\n", LoadAverage());
  fann_destroy(base);
  return 0;
}
