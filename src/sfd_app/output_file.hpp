#pragma once
/// \file output_file.hpp
/// Every file the tools write goes through OutputFile, so that none is ever
/// left half-written or lost:
///  - "-" is standard output;
///  - an existing target that is a device (such as /dev/stdout) or a FIFO is
///    written through, never replaced; a symbolic link to a file is refused;
///  - anything else is written to a unique temporary file beside the target
///    (mkstemp), flushed to disk (fsync) and renamed over it only when complete.
///    The temporary file is removed if writing fails, if the OutputFile is
///    dropped uncommitted, and on every signal that ends the process (see
///    install_cleanup_handlers).

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace sfd::app {

class OutputFile {
 public:
  /// Opens `path` for writing as above. Throws sfd::Error (naming the path) if
  /// it cannot be created.
  explicit OutputFile(const std::filesystem::path& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::FILE* stream() const { return f_; }
  /// Writes `text`; throws sfd::Error naming the path if it cannot.
  void write(const std::string& text);
  bool is_stdout() const { return to_stdout_; }
  const std::filesystem::path& target() const { return target_; }  ///< "-" for standard output
  bool in_place() const { return temporary_.empty(); }  ///< standard output or a device: no rename

  /// Flushes and syncs the data (a full disk shows here), without moving it
  /// into place yet. Throws sfd::Error if any write failed; the target then
  /// keeps its old contents.
  void finish();
  /// finish(), then moves the data into place. Throws sfd::Error as finish().
  void commit();

 private:
  void discard() noexcept;

  std::filesystem::path target_, temporary_;  // temporary_ empty: written in place
  std::filesystem::path created_;             // the topmost folder opening created, until committed
  std::FILE* f_ = nullptr;
  bool to_stdout_ = false, committed_ = false, finished_ = false;
  int slot_ = -1;  // entry in the signal-cleanup registry
};

/// True when `a` and `b` name one output: the same inode where both exist (links
/// followed), else the same absolute path with links and "." ".." resolved; "-" is standard output.
bool same_output(const std::filesystem::path& a, const std::filesystem::path& b);

/// Throws sfd::Error if `path` cannot be written as OutputFile writes it: a
/// folder, a symbolic link to a file, or a new file under something that is no
/// folder or that sfd may not write in. "-" passes.
void check_writable(const std::filesystem::path& path);

/// Throws sfd::Error naming the first path of `outputs` that cannot be written
/// (check_writable) or that names the same file as an earlier one (same_output):
/// the check before any work.
void check_distinct_outputs(const std::vector<std::filesystem::path>& outputs);

/// Files that belong together (a design's gains, header and plots): each is
/// written to its temporary file as it comes, and all are moved into place by
/// commit() at the end, so a failure on the way leaves the old set, not a mix:
/// those written in place (standard output, devices) are committed first, then
/// every file is completed on disk, and only then are all renamed. A folder that
/// was created for a file of a set that fails is removed again.
/// add() refuses a path that names a file already in the set (same_output).
class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  // an uncommitted set: its files discarded, the last first (so their new folders empty)
  OutputFile& add(const std::filesystem::path& path);
  void write(const std::filesystem::path& path, const std::string& text) { add(path).write(text); }
  void commit();

 private:
  std::vector<std::unique_ptr<OutputFile>> files_;
};

/// Writes `text` to `path` through an OutputFile.
void write_output(const std::filesystem::path& path, const std::string& text);

/// Keeps standard output for data ("-" outputs) and sends everything the tool
/// prints there to stderr instead, so that a report never mixes with piped
/// data. Call from main() before anything is printed. Throws sfd::Error.
void keep_stdout_for_data();

/// Throws sfd::Error if `output` names the same file as `input` (which writing
/// would destroy); `what` names the output option in the message.
void check_not_input(const std::filesystem::path& output, const std::filesystem::path& input, const std::string& what);

/// Every signal whose default action ends the process (INT, TERM, HUP, QUIT,
/// PIPE, USR1, USR2, ALRM, XCPU, XFSZ; one the parent ignores stays ignored)
/// removes every temporary file in progress, then ends the process as the
/// signal would (status 128 + its number). Call once from main(); `on_signal`,
/// if given, runs first for SIGINT and SIGTERM (e.g. to ask long work to stop
/// instead: return true to keep running). Also checks at exit that standard
/// output took everything written to it: if not, says so and exits 1.
void install_cleanup_handlers(bool (*on_signal)(int) = nullptr);

}  // namespace sfd::app
