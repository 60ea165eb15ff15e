#include "sfd_app/output_file.hpp"

#include <atomic>
#include <csignal>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sfd/error.hpp"

namespace sfd::app {
namespace {

// Temporary files in progress, for the signal handler: fixed slots of plain
// chars, claimed and released with atomics (a handler may read them any time).
constexpr int slots = 64;
char paths[slots][4096];
std::atomic<bool> used[slots];
bool (*user_handler)(int) = nullptr;
std::FILE* data_stdout = nullptr;  // the original standard output, after keep_stdout_for_data

int claim(const std::string& path) {
  if (path.size() >= sizeof paths[0]) return -1;
  for (int i = 0; i < slots; ++i) {
    bool expected = false;
    if (used[i].compare_exchange_strong(expected, true)) {
      used[i] = false;  // not visible to the handler until the path is complete
      std::memcpy(paths[i], path.c_str(), path.size() + 1);
      used[i] = true;
      return i;
    }
  }
  return -1;  // more than 64 at once: that file is not cleaned up on a signal
}

void release(int slot) {
  if (slot >= 0) used[slot] = false;
}

// Every signal whose default action ends the process: each removes the temporaries first.
constexpr int ending_signals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGUSR1, SIGUSR2, SIGALRM, SIGXCPU, SIGXFSZ};

extern "C" void on_signal(int sig) {
  if ((sig == SIGINT || sig == SIGTERM) && user_handler && user_handler(sig)) return;
  for (int i = 0; i < slots; ++i)
    if (used[i]) ::unlink(paths[i]);  // async-signal-safe
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

namespace {

/// The topmost folder on the way to `folder` that does not exist ("" when `folder`
/// exists): writing a file in `folder` creates it and those below it.
std::filesystem::path first_missing_folder(const std::filesystem::path& folder) {
  std::filesystem::path missing;
  std::error_code ec;
  for (auto dir = folder; !dir.empty() && !std::filesystem::exists(dir, ec); dir = dir.parent_path()) {
    missing = dir;
    if (dir == dir.parent_path()) break;
  }
  return missing;
}

}  // namespace

void check_writable(const std::filesystem::path& path) {
  if (path == "-") return;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) detail::raise(path.string(), "is a directory");
    struct stat to {};
    const bool resolves = ::stat(path.c_str(), &to) == 0;
    // A link to a file would be written through at once, beyond the reach of the
    // command's commit: refused. /dev's links (/dev/stdout) are devices' names.
    if (S_ISLNK(st.st_mode) && (!resolves || S_ISREG(to.st_mode) || S_ISDIR(to.st_mode)) &&
        path.lexically_normal().string().rfind("/dev/", 0) != 0)
      detail::raise(path.string(), "is a symbolic link", resolves ? " to " + std::filesystem::read_symlink(path).string() : std::string(" that leads nowhere"),
                    ": sfd writes no output through a link (a failing command would already have changed its "
                    "target); give the target's own path, or remove the link");
    return;
  }
  // A new file: the nearest folder on its path that exists must be a folder sfd may write in
  // (the ones below it are created when the file is written).
  const std::filesystem::path parent = path.has_parent_path() ? path.parent_path() : ".";
  const std::filesystem::path missing = first_missing_folder(parent);
  std::filesystem::path folder = missing.empty() ? parent : missing.parent_path();
  if (folder.empty()) folder = ".";  // a relative path's first folder is in the working directory
  if (::stat(folder.c_str(), &st) != 0)
    detail::raise(path.string(), "cannot write in ", folder.string(), ": ", std::strerror(errno));
  if (!S_ISDIR(st.st_mode))
    detail::raise(path.string(), "cannot create directory ", parent.string(), ": ", folder.string(), " is not a directory");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    detail::raise(path.string(), "cannot write in ", folder.string(), ": ", std::strerror(errno));
}

OutputFile::OutputFile(const std::filesystem::path& path) : target_(path) {
  if (path == "-") {
    f_ = data_stdout ? data_stdout : stdout;
    to_stdout_ = true;
    return;
  }
  check_writable(path);
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    f_ = std::fopen(path.c_str(), "w");  // a device or FIFO: write through it
    if (!f_) detail::raise(path.string(), "cannot write: ", std::strerror(errno));
    return;
  }
  std::error_code ec;
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  if (path.has_parent_path()) created_ = first_missing_folder(folder);  // removed again if the file is discarded
  if (path.has_parent_path() && (std::filesystem::create_directories(folder, ec), ec))
    detail::raise(path.string(), "cannot create directory ", folder.string(), ": ", ec.message());
  std::string pattern = (folder / ("." + path.filename().string() + ".XXXXXX")).string();
  // No signal between creating the temporary file and registering it for removal.
  sigset_t ending, before;
  sigemptyset(&ending);
  for (int sig : ending_signals) sigaddset(&ending, sig);
  pthread_sigmask(SIG_BLOCK, &ending, &before);
  const int fd = ::mkstemp(pattern.data());
  const int made = errno;
  if (fd >= 0) slot_ = claim(pattern);
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
  if (fd < 0) detail::raise(path.string(), "cannot write in ", folder.string(), ": ", std::strerror(made));
  ::fchmod(fd, 0666 & ~[] {
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }());  // the permissions a plain fopen would give
  temporary_ = pattern;
  f_ = ::fdopen(fd, "w");
  if (!f_) {
    ::close(fd);
    discard();
    detail::raise(path.string(), "cannot write file");
  }
}

OutputFile::~OutputFile() {
  if (!committed_) discard();
}

void OutputFile::discard() noexcept {
  if (f_ && !to_stdout_) std::fclose(f_);
  f_ = nullptr;
  if (!temporary_.empty()) {
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
  release(slot_);
  slot_ = -1;
  // The folders this file's opening created, if nothing else came into them.
  std::error_code ec;
  for (auto dir = target_.parent_path(); !created_.empty(); dir = dir.parent_path()) {
    if (!std::filesystem::is_empty(dir, ec) || ec || !std::filesystem::remove(dir, ec)) break;
    if (dir == created_) break;
  }
  created_.clear();
}

void OutputFile::finish() {
  if (committed_ || finished_) return;
  int why = 0;  // errno of the first step that failed
  if (std::fflush(f_) != 0 || std::ferror(f_) != 0) why = errno ? errno : EIO;
  if (to_stdout_) {
    committed_ = true;
    if (why) detail::raise("standard output", "write failed");
    return;
  }
  if (!why && !temporary_.empty() && ::fsync(::fileno(f_)) != 0) why = errno;
  if (std::fclose(f_) != 0 && !why) why = errno;
  f_ = nullptr;
  if (why) {
    discard();
    detail::raise(target_.string(), "write failed: ", std::strerror(why));
  }
  finished_ = true;
  if (temporary_.empty()) committed_ = true;  // a device: written in place
}

void OutputFile::commit() {
  finish();
  if (committed_) return;
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) {
    const std::string why = ec.message();
    discard();
    detail::raise(target_.string(), "cannot write file: ", why);
  }
  release(slot_);
  slot_ = -1;
  created_.clear();  // the folders now hold the file
  committed_ = true;
}

void OutputFile::write(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), f_) != text.size())
    detail::raise(to_stdout_ ? std::string("standard output") : target_.string(), "write failed");
}

bool same_output(const std::filesystem::path& a, const std::filesystem::path& b) {
  if (a == "-" || b == "-") return a == b;
  std::error_code ec;
  if (std::filesystem::equivalent(a, b, ec)) return true;  // both exist: one inode, links followed
  const auto where = [](const std::filesystem::path& p) {
    std::error_code e;
    const auto w = std::filesystem::weakly_canonical(std::filesystem::absolute(p, e), e);
    return e ? std::filesystem::absolute(p).lexically_normal() : w;
  };
  return where(a) == where(b);
}

OutputFile& OutputSet::add(const std::filesystem::path& path) {
  std::vector<std::filesystem::path> all{path};
  for (const auto& f : files_) all.push_back(f->target());
  check_distinct_outputs(all);
  files_.push_back(std::make_unique<OutputFile>(path));
  return *files_.back();
}

OutputSet::~OutputSet() {
  while (!files_.empty()) files_.pop_back();
}

void OutputSet::commit() {
  // What is written in place (standard output, a device) can still fail: those first.
  // Then every temporary file is flushed to disk, where a full disk shows, and only
  // when all are complete are they renamed, so that a failure leaves every old file.
  for (auto& f : files_)
    if (f->in_place()) f->commit();
  for (auto& f : files_) f->finish();
  for (auto& f : files_) f->commit();
}

void check_distinct_outputs(const std::vector<std::filesystem::path>& outputs) {
  for (const auto& out : outputs) check_writable(out);
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (same_output(outputs[i], outputs[j]))
        detail::raise(outputs[i].string(), outputs[i] == "-" ? "standard output is given to two outputs of one command"
                                                             : "is also '" + outputs[j].string() +
                                                                   "', another output of the same command: one would "
                                                                   "replace the other");
}

void write_output(const std::filesystem::path& path, const std::string& text) {
  OutputFile out(path);
  out.write(text);
  out.commit();
}

void keep_stdout_for_data() {
  if (data_stdout) return;
  const int fd = ::dup(STDOUT_FILENO);
  if (fd < 0 || !(data_stdout = ::fdopen(fd, "w")) || ::dup2(STDERR_FILENO, STDOUT_FILENO) < 0)
    detail::raise("standard output", "cannot be kept for data: ", std::strerror(errno));
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // the report now shares stderr with progress lines
}

void check_not_input(const std::filesystem::path& output, const std::filesystem::path& input, const std::string& what) {
  if (output == "-" || input == "-") return;
  std::error_code ec;
  if (std::filesystem::equivalent(output, input, ec))
    detail::raise(what, "'", output.string(), "' is the input file '", input.string(),
                  "': writing it would destroy the data being read");
}

namespace {

// At exit: standard output is an output like any file, so data or a report
// that did not reach it (a full disk, a closed pipe) is an error, not exit 0.
extern "C" void check_stdout_at_exit() {
  for (std::FILE* f : {data_stdout, stdout}) {
    if (!f) continue;
    errno = 0;
    if (std::fflush(f) != 0 || std::ferror(f)) {
      const char* why = errno ? std::strerror(errno) : "a write failed";
      std::fprintf(stderr, "%s: error: standard output: cannot write (%s): the output is incomplete\n",
                   program_invocation_short_name, why);
      std::_Exit(1);
    }
  }
}

}  // namespace

void install_cleanup_handlers(bool (*handler)(int)) {
  user_handler = handler;
  for (int sig : ending_signals) {
    struct sigaction old {};
    // A signal ignored by the parent (nohup's SIGHUP, a shell's SIGPIPE) stays ignored.
    if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN && sig != SIGINT && sig != SIGTERM) continue;
    std::signal(sig, on_signal);
  }
  static const bool registered = std::atexit(check_stdout_at_exit) == 0;
  (void)registered;
}

}  // namespace sfd::app
