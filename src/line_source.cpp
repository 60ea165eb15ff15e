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
                " bytes (no newline): not a CSV row");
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
      return true;
    }
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) detail::raise(source_, "cannot read (", std::strerror(errno), ")");
    if (!follow_) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a followed file: wait for more
  }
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
