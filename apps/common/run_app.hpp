#pragma once
// The one catch site of every gerosim app: parses the command line, runs the chosen command and
// turns errors into a message on stderr and an exit code from gerosim::ExitCode
// (docs/exit-codes.md). Each command is a class: declare options, validate, execute.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <vector>

#include "gerosim/core/error.hpp"
#include "gerosim/core/version.hpp"

namespace gerosim::apps {

class Command {
public:
  virtual ~Command() = default;
  /// Registers the subcommand and its options on the app.
  virtual CLI::App* declare(CLI::App& app) = 0;
  /// Checks option values beyond what CLI11 checks; throws InputError.
  virtual void validate() {}
  virtual void execute() = 0;
};

/// Results printed on stdout (--json, --csv) are results too: a full device, a closed stdout or
/// a full disk is an I/O error (exit 5), not a success with truncated output.
inline void check_standard_output() {
  std::cout.flush();
  const bool failed = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (failed)
    throw IoError(fmt::format("standard output: writing the results failed ({}): they are incomplete",
                              errno ? std::strerror(errno) : "stream error"));
}

/// A closed standard stream would lend its number to the next file opened (a temporary output
/// would then receive what is printed): each is held by /dev/null, stdout opened read-only so
/// that printing results to it fails, as it must.
inline void hold_closed_standard_streams() {
  for (int fd : {STDIN_FILENO, STDOUT_FILENO, STDERR_FILENO}) {
    if (::fcntl(fd, F_GETFD) >= 0 || errno != EBADF) continue;
    const int held = ::open("/dev/null", fd == STDERR_FILENO ? O_WRONLY : O_RDONLY);
    if (held >= 0 && held != fd) ::dup2(held, fd), ::close(held);
  }
}

inline int run_app(int argc, char** argv, const std::string& name, const std::string& description,
                   const std::vector<std::unique_ptr<Command>>& commands) {
#if defined(__GLIBC__)
  // Freed memory stays with the process: glibc gives blocks above 128 kB back to the kernel at
  // every free until its adaptive threshold has grown, and a short process (a table build) then
  // page-faults the same megabytes in again and again: 16 % fewer page faults and 0.25 -> 0.22 s
  // for G78's table. Only above 64 MB is memory mapped and unmapped per block.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  // A file-size limit makes a write fail with EFBIG and take the ordinary exit-5 path (the
  // default action of SIGXFSZ kills the process without a word and leaves temporaries).
  std::signal(SIGXFSZ, SIG_IGN);
  hold_closed_standard_streams();
  CLI::App app{description, name};
  app.set_version_flag("--version", fmt::format("{} {} (git {})\nLicence: GPL-3.0-or-later (LICENSE; the dependencies' licences: "
                                                 "docs/licences.md, installed in share/doc/gerosim/ under the prefix). "
                                                 "There is no warranty.",
                                                 name, version(), git_commit()));
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, Command*>> registered;
  for (const auto& c : commands) registered.emplace_back(c->declare(app), c.get());
  // An unknown command word is named (CLI11 would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const auto& [sub, command] : registered) {
      found = found || sub->get_name() == argv[1];
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found) {
      std::cerr << fmt::format("{}: error: '{}' is not a command: expected one of {} (see {} --help)\n", name,
                               std::string(argv[1]).substr(0, 60), known, name);
      return static_cast<int>(ExitCode::usage);
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version or the parse error
    return rc == 0 ? 0 : static_cast<int>(ExitCode::usage);
  }
  try {
    for (auto [sub, command] : registered)
      if (sub->parsed()) {
        command->validate();
        command->execute();
      }
    check_standard_output();
    return 0;
  } catch (const Error& e) {
    std::cerr << fmt::format("{}: error: {}\n", name, e.what());
    return static_cast<int>(e.code());
  } catch (const std::bad_alloc&) {
    std::cerr << fmt::format("{}: error: out of memory\n", name);
    return static_cast<int>(ExitCode::internal);
  } catch (const std::exception& e) {
    std::cerr << fmt::format("{}: internal error (please report): {}\n", name, e.what());
    return static_cast<int>(ExitCode::internal);
  }
}

/// Progress line on stderr, rewritten in place when stderr is a terminal.
void print_progress(const char* what, int done, int total, const std::string& detail = {});

}  // namespace gerosim::apps
