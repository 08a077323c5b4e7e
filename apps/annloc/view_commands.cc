// annloc view: (re)writes the replay page of a run directory from the frames
// the run recorded (io/run_view.h).
//
//   annloc view out/run                  # out/run/view.html
//   annloc view out/run -o /tmp/run.html --max-frames 500
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "annloc/io/run_view.h"
#include "apps/annloc/commands.h"

namespace annloc::cli {

void RegisterViewCommands(CLI::App& app) {
  struct Args {
    std::string dir;
    std::string output;
    std::string stem = "view";
    io::RunViewOptions options;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "view", "write the interactive replay page (one self-contained HTML file) of a run");
  c->add_option("run_dir", a->dir, "run directory (written by localize, replay, experiments)")
      ->required();
  c->add_option("-o,--output", a->output, "page to write (default RUN_DIR/<stem>.html)");
  c->add_option("--stem", a->stem, "which view of the directory: <stem>_frames.jsonl")
      ->capture_default_str();
  c->add_option("--max-frames", a->options.max_frames, "frames kept in the page, [2, 100000]")
      ->capture_default_str();
  c->callback([a] {
    const std::filesystem::path page = io::WriteRunView(a->dir, a->output, a->stem, a->options);
    std::printf("view: %s (%.1f MB)\n", page.c_str(),
                static_cast<double>(std::filesystem::file_size(page)) / 1e6);
  });
}

}  // namespace annloc::cli
