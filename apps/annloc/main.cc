// annloc: mobile-robot localization with artificial neural networks.
// See README.md for a tour of the commands.

#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "CLI/CLI.hpp"
#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/io/limits.h"
#include "annloc/io/output_guard.h"
#include "annloc/version.h"
#include "apps/annloc/commands.h"

namespace {

// 'text' on one line: control bytes and bytes that are not UTF-8 become
// \xNN, so a message quoting a binary file cannot drive the terminal.
std::string Printable(const std::string& text) {
  std::string out;
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  auto escape = [&out](unsigned char c) {
    char buf[8];
    std::snprintf(buf, sizeof(buf), "\\x%02x", c);
    out += buf;
  };
  for (size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    if (c < 0x20 || c == 0x7f) {
      escape(c);
      ++i;
      continue;
    }
    if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    // A well-formed UTF-8 sequence (2..4 bytes) is kept as it is.
    const size_t len = c >= 0xc2 && c <= 0xdf   ? 2
                       : c >= 0xe0 && c <= 0xef ? 3
                       : c >= 0xf0 && c <= 0xf4 ? 4
                                                : 0;
    bool ok = len > 0 && i + len <= n;
    for (size_t k = 1; ok && k < len; ++k) ok = (s[i + k] & 0xc0) == 0x80;
    if (ok) {
      out.append(text, i, len);
      i += len;
    } else {
      escape(c);
      ++i;
    }
  }
  return out;
}

int Fail(const std::string& message) {
  annloc::io::RollbackOutputs();
  annloc::log::Errorf("%s", Printable(message).c_str());
  return 2;
}

// The deepest subcommand the parser entered.
const CLI::App* Deepest(const CLI::App& app) {
  const CLI::App* a = &app;
  while (true) {
    const auto subs = a->get_subcommands();
    if (subs.empty()) return a;
    a = subs.front();
  }
}

// "unknown command 'frobnicate' (commands: ...)" when the word after the
// deepest command given is not one of its subcommands.
std::string UnknownCommand(const CLI::App& app, int argc, char** argv) {
  const CLI::App* where = Deepest(app);
  const auto subs =
      where->get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); });
  if (subs.empty() || where->get_require_subcommand_min() == 0) return "";
  // The word after the deepest command's name in argv.
  int first = 1;
  if (where != &app) {
    for (int i = 1; i < argc; ++i) {
      if (where->get_name() == argv[i]) {
        first = i + 1;
        break;
      }
    }
  }
  std::string word;
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--max-memory") {
      ++i;
      continue;
    }
    if (!a.empty() && a[0] != '-') {
      word = a;
      break;
    }
  }
  if (word.empty()) return "";
  std::string names;
  for (const CLI::App* s : subs) names += (names.empty() ? "" : ", ") + s->get_name();
  const std::string prefix = where == &app ? "" : where->get_name() + ": ";
  return prefix + "unknown command '" + word + "' (commands: " + names + ")";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"annloc: mobile-robot localization with neural networks"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "annloc " ANNLOC_VERSION);
  app.add_option_function<double>(
         "--max-memory",
         [](double mb) {
           annloc::Require(mb >= 1 && mb <= 1e9, "--max-memory: must be in [1, 1e9] MB");
           annloc::io::SetMemoryLimit(static_cast<uint64_t>(mb * (1 << 20)));
         },
         "Memory bound (MB) checked by every reader and against the counts, durations and "
         "spacings given (default 2048)")
      ->trigger_on_parse();
  app.add_flag_callback(
         "-q,--quiet", [] { annloc::log::SetLevel(annloc::log::Level::kWarning); },
         "Only warnings and errors on standard error (no notes)")
      ->trigger_on_parse();
  app.add_flag_callback(
         "-v,--verbose", [] { annloc::log::SetLevel(annloc::log::Level::kDebug); },
         "Also debug lines on standard error")
      ->trigger_on_parse();
  annloc::cli::RegisterWorldCommands(app);
  annloc::cli::RegisterSimCommands(app);
  annloc::cli::RegisterNnCommands(app);
  annloc::cli::RegisterLocalizeCommands(app);
  annloc::cli::RegisterMapCommands(app);
  annloc::cli::RegisterExperimentCommands(app);
  annloc::cli::RegisterBagCommands(app);
  annloc::cli::RegisterViewCommands(app);
  annloc::cli::RegisterTrainCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    // Raised by a command that ran but failed (e.g. reproduce with a failed
    // experiment); its message was already printed.
    if (*e.what() != '\0') {
      annloc::log::Errorf("%s", Printable(e.what()).c_str());
    }
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    const std::string unknown = UnknownCommand(app, argc, argv);
    return Fail(unknown.empty() ? e.what() : unknown);
  } catch (const annloc::InputError& e) {
    return Fail(e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    // A file system call that failed (permissions, a full disk, a path
    // through a file): the user's environment, not a defect.
    std::string what = e.code().message();
    if (!e.path1().empty()) what = "'" + e.path1().string() + "': " + what;
    if (!e.path2().empty()) what += " ('" + e.path2().string() + "')";
    return Fail(what);
  } catch (const std::bad_alloc&) {
    return Fail("out of memory (lower the sizes asked for, or the --max-memory limit)");
  } catch (const std::exception& e) {
    annloc::io::RollbackOutputs();
    annloc::log::Errorf("internal error: %s", Printable(e.what()).c_str());
    return 1;
  }
  annloc::io::KeepOutputs();
  return 0;
}
