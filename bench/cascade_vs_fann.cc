// annloc's Cascade2 against libfann 2.2's fann_cascadetrain_on_data on
// FANN's own benchmark problems shipped in data/fann-benchmarks (two-spiral,
// parity8, abelone, building by default). Both engines start from the same
// network (FANN-created, weights from srand(1)) with FANN's default cascade
// parameters, RPROP, the same output activation, and draw the candidates'
// initial weights from the same rand() sequence (srand(2) before each run).
// Per problem it prints the hidden neurons each added, the final training
// MSE (FANN's, symmetric errors halved) and test MSE of each, the seconds
// each took (CPU time of the one thread each uses), and the time ratio
// FANN / annloc. The two runs alternate in
// this process (FANN first, then annloc, per round), so the ratio compares
// the same machine conditions; with several rounds the median time is
// shown. Each ratio is also printed as a "ratio:" line for bench/run.sh.
//
// Usage: cascade_vs_fann [--quick] [--rounds R] [--max-neurons N] [PROBLEM...]
//   PROBLEM       a stem in data/fann-benchmarks (reads STEM.train.gz and
//                 STEM.test.gz); default two-spiral parity8 abelone building
//   --max-neurons hidden neurons to add at most (default 10; --quick: 3)
//   --rounds R    interleaved repetitions (default 1)
// Run from the source directory (or set ANNLOC_DATA to the data directory).
#include <floatfann.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/fann_data_io.h"
#include "annloc/nn/cascade.h"
#include "annloc/nn/fann_test_util.h"
#include "annloc/nn/trainer.h"

namespace {

using annloc::nn::CascadeOptions;
using annloc::nn::CascadeResult;
using annloc::nn::Network;
using annloc::nn::TrainData;

// CPU seconds of this thread: both engines run single-threaded here, and
// on a shared machine the wall clock also counts other processes' time.
double Now() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::string ReadGz(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw annloc::InputError(path + ": cannot open");
  std::string s;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof buf)) > 0) s.append(buf, static_cast<size_t>(n));
  gzclose(f);
  return s;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Outcome {
  int neurons = 0;
  double train_mse = 0, test_mse = 0, seconds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int rounds = 1, max_neurons = 10;
  std::vector<std::string> problems;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      max_neurons = 3;
    } else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--max-neurons") && i + 1 < argc) {
      max_neurons = std::max(1, std::atoi(argv[++i]));
    } else {
      problems.push_back(argv[i]);
    }
  }
  if (problems.empty()) problems = {"two-spiral", "parity8", "abelone", "building"};
  const char* env = std::getenv("ANNLOC_DATA");
  const std::string dir = std::string(env ? env : "data") + "/fann-benchmarks/";
  std::printf("Cascade2, max %d neurons, FANN defaults (RPROP, 80 candidates), %d round(s)\n",
              max_neurons, rounds);
  std::printf("%-11s %5s %6s | %-28s | %-28s | %7s\n", "problem", "train", "in/out",
              "libfann: neurons MSE test s", "annloc: neurons MSE test s", "ratio");
  try {
    for (const std::string& name : problems) {
      const TrainData train =
          annloc::io::ParseFannData<float>(ReadGz(dir + name + ".train.gz"), name + ".train");
      const TrainData test =
          annloc::io::ParseFannData<float>(ReadGz(dir + name + ".test.gz"), name + ".test");
      annloc::nn::fann_test::FannData ftrain(train), ftest(test);
      std::vector<double> fann_s, annloc_s;
      Outcome f, a;
      for (int r = 0; r < rounds; ++r) {
        struct fann* ann = fann_create_shortcut(2, train.num_inputs, train.num_outputs);
        fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
        srand(1);
        fann_randomize_weights(ann, -0.1f, 0.1f);
        const Network start = annloc::nn::fann_test::NetworkFromFann(ann);
        srand(2);
        double t0 = Now();
        fann_cascadetrain_on_data(ann, ftrain.d, static_cast<unsigned>(max_neurons), 0, 0.0f);
        // libfann 2.2's fann_destroy does not free the candidate scores.
        free(ann->cascade_candidate_scores);
        ann->cascade_candidate_scores = nullptr;
        fann_s.push_back(Now() - t0);
        f.neurons = static_cast<int>(fann_get_num_layers(ann)) - 2;
        f.train_mse = fann_test_data(ann, ftrain.d);
        f.test_mse = fann_test_data(ann, ftest.d);
        fann_destroy(ann);

        CascadeOptions o;
        o.max_neurons = max_neurons;
        o.neurons_between_reports = 0;
        o.uniform = [](float lo, float hi) {
          return lo + (hi - lo) * static_cast<float>(rand()) / (RAND_MAX + 1.0f);
        };
        annloc::Rng unused(1);
        srand(2);
        t0 = Now();
        const CascadeResult res = annloc::nn::CascadeTrain(start, train, o, unused);
        annloc_s.push_back(Now() - t0);
        a.neurons = res.network.num_layers() - 2;
        a.train_mse = annloc::nn::Evaluate(res.network, train).mse_fann;
        a.test_mse = annloc::nn::Evaluate(res.network, test).mse_fann;
      }
      f.seconds = Median(fann_s);
      a.seconds = Median(annloc_s);
      std::printf("%-11s %5zu %3d/%-2d | %3d %9.3g %9.3g %6.2f | %3d %9.3g %9.3g %6.2f | %6.1fx\n",
                  name.c_str(), train.size(), train.num_inputs, train.num_outputs, f.neurons,
                  f.train_mse, f.test_mse, f.seconds, a.neurons, a.train_mse, a.test_mse, a.seconds,
                  f.seconds / a.seconds);
      std::printf(
          "ratio: annloc/FANN | Cascade2 training, %s (%d hidden at most; test MSE annloc %.3g, "
          "FANN %.3g), CPU time | %.3f s | %.3f s | %.1f\n",
          name.c_str(), max_neurons, a.test_mse, f.test_mse, a.seconds, f.seconds,
          f.seconds / a.seconds);
      std::fflush(stdout);
    }
  } catch (const annloc::InputError& e) {
    std::fprintf(stderr, "cascade_vs_fann: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
