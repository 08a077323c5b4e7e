// Whole training jobs as a user runs them, annloc against libfann 2.2: each
// job is one process that reads the .data, reads the initial .net, trains
// RPROP and saves the net. annloc's is `annloc nn train DATA --init NET
// --algorithm rprop --epochs E -o OUT`, FANN's the C program fann_peer
// (bench/fann_peer.c). Both start from the same initial weights (written by
// libfann: 3 layers, SIGMOID_SYMMETRIC, U[-0.1, 0.1] from srand(1)).
//
// Problems: FANN's 16 benchmark sets (data/fann-benchmarks, as FANN ships
// them in its datasets/ folder) with 16 hidden units and 200 epochs, and
// 360-30-3 on 2000 random samples (a laser scan to a pose) with 500 epochs,
// on 1 and 2 threads. The processes of one problem run interleaved (FANN,
// annloc, FANN, ...) for R rounds; the table shows the median wall time and
// CPU time (user + system) of each, their ratios, and both engines' MSE on
// the problem's test set (each computed by its own library on its own saved
// net). Each ratio is also printed as a "ratio:" line.
//
// Usage: nn_whole_job [--rounds R] [--quick] [--only NAME]
//   --rounds R  interleaved repetitions (default 3; --quick: 1)
//   --quick     two small problems and 360-30-3 at 50 epochs, 1 round
// Lines starting with "ratio:" are collected by bench/run.sh.
#include <fcntl.h>
#include <floatfann.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "annloc/io/carmen.h"
#include "annloc/io/fann_data_io.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/nn/fann_test_util.h"
#include "annloc/nn/trainer.h"
#include "annloc/source_dir.h"
#include "bench/bench_util.h"

extern char** environ;

namespace {

using annloc::bench::LoadAverage;
using annloc::bench::Median;
using annloc::bench::Now;

namespace fs = std::filesystem;

// A finished process: wall seconds from spawn to exit, and the CPU seconds
// (user + system, all its threads) the kernel accounted to it. On a machine
// shared with other work the CPU time is the steadier figure of the two.
struct Times {
  double wall = 0, cpu = 0;
};

// Runs argv as a process with stdout/stderr to /dev/null. Exits the
// benchmark if the process fails.
Times TimeProcess(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const double t0 = Now();
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  struct rusage ru {};
  if (rc == 0) wait4(pid, &status, 0, &ru);
  Times t;
  t.wall = Now() - t0;
  t.cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
          1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd;
    for (const auto& a : args) cmd += a + " ";
    std::fprintf(stderr, "nn_whole_job: failed: %s\n", cmd.c_str());
    std::exit(1);
  }
  return t;
}

struct Problem {
  std::string name;
  fs::path train, test;
  int in = 0, hidden = 16, out = 0, epochs = 200;
  std::vector<int> threads = {1};
};

struct Result {
  std::vector<double> fann, fann_cpu;
  std::vector<std::vector<double>> annloc, annloc_cpu;  // per thread count
  double fann_mse = 0;
  std::vector<double> annloc_mse;
};

}  // namespace

int main(int argc, char** argv) {
  int rounds = 3;
  bool quick = false;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
      rounds = 1;
    } else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "usage: nn_whole_job [--rounds R] [--quick] [--only NAME]\n");
      return 2;
    }
  }
  const std::string annloc = ANNLOC_CLI, peer = FANN_PEER;
  const fs::path sets = fs::path(ANNLOC_SOURCE_DIR) / "data" / "fann-benchmarks";
  const fs::path dir = fs::temp_directory_path() / ("annloc_whole_job_" + std::to_string(getpid()));
  fs::create_directories(dir);

  // The data as the engines read it: plain FANN .data files.
  std::vector<Problem> problems;
  const char* names[] = {"abelone",      "bank32fm", "bank32nh", "building",
                         "census-house", "diabetes", "gene",     "kin32fm",
                         "mushroom",     "parity13", "parity8",  "pumadyn-32fm",
                         "robot",        "soybean",  "thyroid",  "two-spiral"};
  for (const char* n : names) {
    if (quick && std::strcmp(n, "two-spiral") && std::strcmp(n, "parity8")) continue;
    if (!only.empty() && only != n) continue;
    Problem p;
    p.name = n;
    p.train = dir / (p.name + ".train");
    p.test = dir / (p.name + ".test");
    for (const auto& [src, dst] : {std::pair{sets / (p.name + ".train.gz"), p.train},
                                   std::pair{sets / (p.name + ".test.gz"), p.test}}) {
      std::ofstream(dst, std::ios::binary) << annloc::io::ReadMaybeGzipped(src);
    }
    const annloc::nn::TrainData d = annloc::io::ReadFannData(p.train);
    p.in = d.num_inputs;
    p.out = d.num_outputs;
    problems.push_back(p);
  }
  if (only.empty() || only == "360-30-3") {
    Problem p;
    p.name = "360-30-3";
    p.train = dir / "scan.train";
    p.test = dir / "scan.test";
    p.in = 360;
    p.hidden = 30;
    p.out = 3;
    p.epochs = quick ? 50 : 500;
    p.threads = {1, 2};
    annloc::io::WriteFannData(p.train, annloc::nn::fann_test::RandomData(12345, 2000, 360, 3));
    annloc::io::WriteFannData(p.test, annloc::nn::fann_test::RandomData(54321, 500, 360, 3));
    problems.push_back(p);
  }

  std::printf(
      "nn_whole_job: whole processes (read .data + .net, RPROP, save), median of %d "
      "interleaved round(s); load average %.1f at start; %u hardware threads\n",
      rounds, LoadAverage(), std::thread::hardware_concurrency());
  std::printf("%-15s %-9s %6s %8s %8s %7s %8s %8s %7s %11s %11s\n", "problem", "net", "epochs",
              "FANN s", "annloc s", "x FANN", "FANN cpu", "ann cpu", "x FANN", "FANN test",
              "annloc test");
  std::vector<double> small_wall, small_cpu;
  for (const Problem& p : problems) {
    const fs::path init = dir / (p.name + ".init.net");
    TimeProcess({peer, "init", std::to_string(p.in), std::to_string(p.hidden),
                 std::to_string(p.out), init.string()});
    Result r;
    r.annloc.resize(p.threads.size());
    r.annloc_cpu.resize(p.threads.size());
    const std::string ep = std::to_string(p.epochs);
    const fs::path fann_out = dir / (p.name + ".fann.net");
    auto annloc_out = [&](int t) {
      return dir / (p.name + ".annloc" + std::to_string(t) + ".net");
    };
    for (int round = 0; round < rounds; ++round) {
      const Times f =
          TimeProcess({peer, "train", p.train.string(), init.string(), ep, fann_out.string()});
      r.fann.push_back(f.wall);
      r.fann_cpu.push_back(f.cpu);
      for (size_t k = 0; k < p.threads.size(); ++k) {
        const Times a =
            TimeProcess({annloc, "nn", "train", p.train.string(), "--init", init.string(),
                         "--algorithm", "rprop", "--epochs", ep, "--threads",
                         std::to_string(p.threads[k]), "-o", annloc_out(p.threads[k]).string()});
        r.annloc[k].push_back(a.wall);
        r.annloc_cpu[k].push_back(a.cpu);
      }
    }
    // Test MSE, each library on its own net.
    {
      struct fann* ann = fann_create_from_file(fann_out.c_str());
      struct fann_train_data* td = fann_read_train_from_file(p.test.c_str());
      r.fann_mse = fann_test_data(ann, td);
      fann_destroy_train(td);
      fann_destroy(ann);
      const annloc::nn::TrainData test = annloc::io::ReadFannData(p.test);
      for (int t : p.threads) {
        const annloc::nn::Network net = annloc::io::ReadFannNet(annloc_out(t));
        r.annloc_mse.push_back(annloc::nn::Evaluate(net, test).mse_fann);
      }
    }
    const double f = Median(r.fann), fc = Median(r.fann_cpu);
    char net[32];
    std::snprintf(net, sizeof net, "%d-%d-%d", p.in, p.hidden, p.out);
    for (size_t k = 0; k < p.threads.size(); ++k) {
      const double a = Median(r.annloc[k]), ac = Median(r.annloc_cpu[k]);
      const int t = p.threads[k];
      std::string label = p.name;
      if (p.threads.size() > 1) label += " " + std::to_string(t) + "t";
      std::printf("%-15s %-9s %6d %8.3f %8.3f %7.1f %8.3f %8.3f %7.1f %11.6f %11.6f\n",
                  label.c_str(), net, p.epochs, f, a, f / a, fc, ac, fc / ac, r.fann_mse,
                  r.annloc_mse[k]);
      if (p.threads.size() == 1) {
        small_wall.push_back(f / a);
        small_cpu.push_back(fc / ac);
        std::printf(
            "ratio: annloc/FANN | nn train whole job %s (%s), CPU time (wall %.1fx) | "
            "%.3f s | %.3f s | %.1f\n",
            p.name.c_str(), net, f / a, ac, fc, fc / ac);
      } else {
        // The large net: wall time is what the user waits for; on one
        // thread the CPU time is the same job measured with less noise.
        std::printf(
            "ratio: annloc/FANN | nn train whole job %s, %d RPROP epochs, %d thread%s, wall "
            "| %.3f s | %.3f s | %.1f\n",
            net, p.epochs, t, t > 1 ? "s" : "", a, f, f / a);
        if (t == 1) {
          std::printf(
              "ratio: annloc/FANN | nn train whole job %s, %d RPROP epochs, 1 thread, CPU "
              "time | %.3f s | %.3f s | %.1f\n",
              net, p.epochs, ac, fc, fc / ac);
        }
      }
    }
    std::fflush(stdout);
  }
  if (!small_wall.empty()) {
    for (const auto& [what, v] :
         {std::pair{"wall", &small_wall}, std::pair{"CPU time", &small_cpu}}) {
      const double lo = *std::min_element(v->begin(), v->end());
      std::printf("FANN's benchmark problems, %s: median %.1fx FANN, lowest %.1fx (%zu problems)\n",
                  what, Median(*v), lo, v->size());
      std::printf(
          "ratio: annloc/FANN | nn train whole job, FANN's %zu benchmark problems "
          "(16 hidden, 200 RPROP epochs), %s, median | - | - | %.1f\n",
          v->size(), what, Median(*v));
      std::printf(
          "ratio: annloc/FANN | nn train whole job, FANN's %zu benchmark problems "
          "(16 hidden, 200 RPROP epochs), %s, lowest | - | - | %.1f\n",
          v->size(), what, lo);
    }
  }
  std::printf("load average at end %.1f\n", LoadAverage());
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}
