#include "sfd_app/line_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <istream>
#include <thread>

#include "sfd/error.hpp"

namespace sfd::app {
namespace {

void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

[[noreturn]] void too_long(const std::string& source, std::size_t line, std::size_t max_line) {
  detail::raise(source + ":" + std::to_string(line), "the line is longer than ", max_line,
                " bytes without a newline: not a CSV row");
}

}  // namespace

StreamLines::StreamLines(std::istream& in, std::string source, std::size_t max_line)
    : in_(in), source_(std::move(source)), max_line_(max_line) {}

bool StreamLines::next_line(std::string& line) {
  line.clear();
  std::streambuf* sb = in_.rdbuf();
  bool any = false;
  for (;;) {
    const int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) break;
    any = true;
    if (c == '\n') break;
    if (line.size() == max_line_) too_long(source_, line_ + 1, max_line_);
    line += char(c);
  }
  if (!any) return false;
  ++line_;
  strip_cr(line);
  return true;
}

FdLines::FdLines(const std::filesystem::path& path, bool follow, const std::atomic<bool>* stop, std::size_t max_line)
    : follow_(follow), stop_(stop), max_line_(max_line), buf_(std::size_t(1) << 16) {
  if (path == "-") {
    fd_ = 0;
    source_ = "standard input";
  } else {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) detail::raise(path.string(), "cannot open file");
    owned_ = true;
    source_ = path.string();
    path_ = path;
  }
  struct stat st {};
  follow_ = follow_ && ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode);  // a pipe's end is its writer's close
}

FdLines::~FdLines() {
  if (owned_) ::close(fd_);
}

bool FdLines::fill() {
  if (begin_ > 0) {  // keep the unfinished line at the front
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);
  for (;;) {
    if (stop_ && stop_->load()) return false;
    const ssize_t got = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
    if (got > 0) {
      end_ += std::size_t(got);
      offset_ += got;
      return true;
    }
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) detail::raise(source_, "cannot read (", std::strerror(errno), ")");
    if (!follow_) return false;
    if (rotated()) continue;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a followed file: wait for more
  }
}

bool FdLines::rotated() {
  if (path_.empty()) return false;
  struct stat open_file {}, named {};
  if (::fstat(fd_, &open_file) != 0) return false;
  const bool truncated = open_file.st_size < offset_;
  // Replaced: the name leads to another file now (a rotation that is still creating it waits).
  const bool replaced = ::stat(path_.c_str(), &named) == 0 && S_ISREG(named.st_mode) &&
                        (named.st_ino != open_file.st_ino || named.st_dev != open_file.st_dev);
  if (!truncated && !replaced) return false;
  if (replaced) {
    const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;  // try again at the next poll
    ::close(fd_);
    fd_ = fd;
  } else if (::lseek(fd_, 0, SEEK_SET) != 0) {
    detail::raise(source_, "truncated while followed, and cannot be read again from its start (",
                  std::strerror(errno), ")");
  }
  const std::size_t dropped = end_ - begin_;
  begin_ = end_ = 0;
  offset_ = 0;
  header_due_ = !header_.empty();
  if (on_rotation_)
    on_rotation_(source_ + (replaced ? " was replaced by a new file" : " was truncated") + " after line " +
                 std::to_string(line_) + ": reading it from its start" +
                 (header_due_ ? ", where its header must come again" : "") +
                 (dropped ? " (an unfinished last line of " + std::to_string(dropped) + " bytes dropped)" : ""));
  return true;
}

bool FdLines::next_line(std::string& line) {
  for (;;) {
    const char* from = buf_.data() + begin_;
    if (const void* nl = std::memchr(from, '\n', end_ - begin_)) {
      const std::size_t n = std::size_t(static_cast<const char*>(nl) - from);
      if (n > max_line_) too_long(source_, line_ + 1, max_line_);
      line.assign(from, n);
      begin_ += n + 1;
      ++line_;
      strip_cr(line);
      if (line_ == 1) header_ = line;
      if (header_due_) {  // the first line of a rotated file: the header again
        header_due_ = false;
        if (line != header_)
          detail::raise(source_ + ":" + std::to_string(line_), "the file that now bears the name does not begin with "
                        "the header read before: it is not the same log");
        continue;
      }
      return true;
    }
    if (end_ - begin_ > max_line_) too_long(source_, line_ + 1, max_line_);
    if (eof_ || !fill()) {
      eof_ = true;
      if (stop_ && stop_->load()) return false;  // stopped: an unfinished line is not a row
      if (end_ == begin_) return false;
      line.assign(buf_.data() + begin_, end_ - begin_);  // the last line has no newline
      begin_ = end_;
      ++line_;
      strip_cr(line);
      return true;
    }
  }
}

}  // namespace sfd::app
