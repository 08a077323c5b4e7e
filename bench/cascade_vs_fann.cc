// annloc's Cascade2 against libfann 2.2's fann_cascadetrain_on_data on
// FANN's own benchmark problems shipped in data/fann-benchmarks (two-spiral,
// parity8, abelone, building by default). Both engines start from the same
// network (FANN-created, weights from srand(S)) with FANN's default cascade
// parameters, the same training algorithm (RPROP unless --algorithm) and
// output activation, and draw the candidates' initial weights (and
// SARPROP's random steps) from the same rand() sequence (srand(S + 1)
// before each run), for each seed S = 1 .. --seeds.
// Per problem it prints the hidden neurons each added, the final training
// MSE (FANN's, symmetric errors halved) and test MSE of each, the seconds
// each took (CPU time of the one thread each uses), and the time ratio
// FANN / annloc. The two runs alternate in
// this process (FANN first, then annloc, per round), so the ratio compares
// the same machine conditions; with several rounds the median time is
// shown. Each problem's ratio is also printed as a "ratio:" line for
// bench/run.sh.
//
// Float sums in another order make the two trajectories part after some
// neurons, so one seed's MSE ratio is partly chance: with several seeds
// the last lines give, per problem, the geometric mean of the MSE ratios
// annloc / libfann and how often annloc ends at an equal or lower MSE.
//
// Usage: cascade_vs_fann [--quick] [--rounds R] [--max-neurons N] [--seeds K]
//                        [--algorithm rprop|quickprop|sarprop] [PROBLEM...]
//   PROBLEM       a stem in data/fann-benchmarks (reads STEM.train.gz and
//                 STEM.test.gz); default two-spiral parity8 abelone building
//   --max-neurons hidden neurons to add at most (default 10; --quick: 3)
//   --rounds R    interleaved repetitions (default 1)
//   --seeds K     starts S = 1 .. K (default 1)
//   --algorithm   the cascade's training algorithm (default rprop)
// Run from the source directory (or set ANNLOC_DATA to the data directory).
#include <floatfann.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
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
  int rounds = 1, max_neurons = 10, seeds = 1;
  std::string algorithm = "rprop";
  std::vector<std::string> problems;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      max_neurons = 3;
    } else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--algorithm") && i + 1 < argc) {
      algorithm = argv[++i];
    } else if (!std::strcmp(argv[i], "--max-neurons") && i + 1 < argc) {
      max_neurons = std::max(0, std::atoi(argv[++i]));
    } else {
      problems.push_back(argv[i]);
    }
  }
  if (problems.empty()) problems = {"two-spiral", "parity8", "abelone", "building"};
  const fann_train_enum alg = algorithm == "quickprop" ? FANN_TRAIN_QUICKPROP
                              : algorithm == "sarprop" ? FANN_TRAIN_SARPROP
                                                       : FANN_TRAIN_RPROP;
  if (alg == FANN_TRAIN_RPROP && algorithm != "rprop") {
    std::fprintf(stderr, "cascade_vs_fann: error: --algorithm: unknown '%s'\n", algorithm.c_str());
    return 2;
  }
  struct Summary {
    std::string name;
    double log_ratio = 0, fann_s = 0, annloc_s = 0;
    int runs = 0, not_worse = 0;
  };
  std::vector<Summary> summaries;
  const char* env = std::getenv("ANNLOC_DATA");
  const std::string dir = std::string(env ? env : "data") + "/fann-benchmarks/";
  std::printf(
      "Cascade2, max %d neurons, FANN defaults (%s, 80 candidates), %d round(s), %d seed(s)\n",
      max_neurons, algorithm.c_str(), rounds, seeds);
  std::printf("%-11s %4s %5s %6s | %-28s | %-28s | %7s\n", "problem", "seed", "train", "in/out",
              "libfann: neurons MSE test s", "annloc: neurons MSE test s", "ratio");
  try {
    for (const std::string& name : problems) {
      const TrainData train =
          annloc::io::ParseFannData<float>(ReadGz(dir + name + ".train.gz"), name + ".train");
      const TrainData test =
          annloc::io::ParseFannData<float>(ReadGz(dir + name + ".test.gz"), name + ".test");
      annloc::nn::fann_test::FannData ftrain(train), ftest(test);
      Summary sum;
      sum.name = name;
      for (int seed = 1; seed <= seeds; ++seed) {
        std::vector<double> fann_s, annloc_s;
        Outcome f, a;
        const unsigned useed = static_cast<unsigned>(seed);
        for (int r = 0; r < rounds; ++r) {
          struct fann* ann = fann_create_shortcut(2, train.num_inputs, train.num_outputs);
          fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
          fann_set_training_algorithm(ann, alg);
          srand(useed);
          fann_randomize_weights(ann, -0.1f, 0.1f);
          const Network start = annloc::nn::fann_test::NetworkFromFann(ann);
          srand(useed + 1);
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
          o.sarprop_uniform = [] { return static_cast<float>(rand()) / RAND_MAX; };
          annloc::Rng unused(1);
          srand(useed + 1);
          t0 = Now();
          const CascadeResult res = annloc::nn::CascadeTrain(start, train, o, unused);
          annloc_s.push_back(Now() - t0);
          a.neurons = res.network.num_layers() - 2;
          a.train_mse = annloc::nn::Evaluate(res.network, train).mse_fann;
          a.test_mse = annloc::nn::Evaluate(res.network, test).mse_fann;
        }
        f.seconds = Median(fann_s);
        a.seconds = Median(annloc_s);
        std::printf(
            "%-11s %4d %5zu %3d/%-2d | %3d %9.4g %9.4g %6.2f | %3d %9.4g %9.4g %6.2f | %6.1fx\n",
            name.c_str(), seed, train.size(), train.num_inputs, train.num_outputs, f.neurons,
            f.train_mse, f.test_mse, f.seconds, a.neurons, a.train_mse, a.test_mse, a.seconds,
            f.seconds / a.seconds);
        std::fflush(stdout);
        if (f.train_mse > 0 && a.train_mse > 0)
          sum.log_ratio += std::log(a.train_mse / f.train_mse);
        sum.not_worse += a.train_mse <= f.train_mse;
        sum.fann_s += f.seconds;
        sum.annloc_s += a.seconds;
        ++sum.runs;
      }
      summaries.push_back(sum);
      std::printf(
          "ratio: annloc/FANN | Cascade2 training, %s (%d hidden at most, %d seed%s; train MSE "
          "annloc/FANN %.4f), CPU time | %.3f s | %.3f s | %.1f\n",
          name.c_str(), max_neurons, sum.runs, sum.runs == 1 ? "" : "s",
          std::exp(sum.log_ratio / sum.runs), sum.annloc_s, sum.fann_s, sum.fann_s / sum.annloc_s);
      std::fflush(stdout);
    }
    if (seeds > 1) {
      std::printf("\n%-11s %-26s %-22s %s\n", "problem", "train MSE annloc/libfann",
                  "annloc <= libfann", "CPU time ratio");
      for (const Summary& sm : summaries) {
        std::printf("%-11s %-26.4f %2d of %-16d %.1fx\n", sm.name.c_str(),
                    std::exp(sm.log_ratio / sm.runs), sm.not_worse, sm.runs,
                    sm.fann_s / sm.annloc_s);
      }
    }
  } catch (const annloc::InputError& e) {
    std::fprintf(stderr, "cascade_vs_fann: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
