#pragma once
/// \file line_source.hpp
/// Lines of text as they arrive, from a stream, a file, a pipe or a file that
/// another program is still writing (followed, as `tail -f` does), with a bound
/// on a line's length so that input without newlines cannot exhaust memory.

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace sfd::app {

/// The longest line a reader takes by default (1 MiB): far above any CSV row.
inline constexpr std::size_t default_max_line = std::size_t(1) << 20;

class LineSource {
 public:
  virtual ~LineSource() = default;
  /// The next line without its '\n' (and without a trailing '\r'); false at the
  /// end. Throws sfd::Error naming `source` for a line longer than the bound.
  virtual bool next_line(std::string& line) = 0;
};

/// Lines of an istream.
class StreamLines : public LineSource {
 public:
  StreamLines(std::istream& in, std::string source, std::size_t max_line = default_max_line);
  bool next_line(std::string& line) override;

 private:
  std::istream& in_;
  std::string source_;
  std::size_t max_line_, line_ = 0;
};

/// Lines read from a file descriptor with read(2), as soon as they arrive.
/// With `follow`, the end of a regular file is not the end: the reader waits
/// for more (polling every 50 ms) until `stop` becomes true; a pipe ends when
/// its writer closes it. A signal that interrupts a read and sets `stop` ends
/// the reading at once, without the unfinished line.
///
/// A followed file that is rotated (truncated in place, or its name given to a
/// new file) is read again from the start of what now bears the name, as
/// `tail -F` does, once the old one is read to its end: its first line must
/// repeat the first line read (the CSV header), and is skipped; an unfinished
/// line the old file ended with is dropped. Each rotation is told to the
/// `on_rotation` callback, if set.
class FdLines : public LineSource {
 public:
  /// Opens `path` ("-": standard input). Throws sfd::Error if it cannot.
  FdLines(const std::filesystem::path& path, bool follow = false, const std::atomic<bool>* stop = nullptr,
          std::size_t max_line = default_max_line);
  ~FdLines() override;
  FdLines(const FdLines&) = delete;
  FdLines& operator=(const FdLines&) = delete;
  bool next_line(std::string& line) override;
  const std::string& source() const { return source_; }
  void on_rotation(std::function<void(const std::string&)> note) { on_rotation_ = std::move(note); }

 private:
  bool fill();     // more bytes into buf_; false at the end
  bool rotated();  // a followed file truncated or replaced: reopened at its start

  int fd_ = -1;
  bool owned_ = false, follow_ = false, eof_ = false, header_due_ = false;
  const std::atomic<bool>* stop_;
  std::filesystem::path path_;
  std::string source_, header_;
  std::size_t max_line_, line_ = 0;
  long long offset_ = 0;  // bytes read from the open file
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;
  std::function<void(const std::string&)> on_rotation_;
};

}  // namespace sfd::app
