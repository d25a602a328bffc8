#include "byte_source.hpp"

#include <algorithm>
#include <cstring>

namespace fieldline::io::detail {

ByteSource::ByteSource(std::FILE* file, std::size_t size, std::size_t buffer_bytes)
    : file_(file),
      buffer_(std::min(size, std::max(kMinBufferBytes, buffer_bytes))),
      data_(buffer_.data()),
      size_(size),
      end_(0) {}

bool ByteSource::refill() {
  if (file_ == nullptr) return false;
  start_ += end_;
  at_ = end_ = 0;
  if (start_ >= size_) return false;
  const std::size_t wanted = std::min(buffer_.size(), size_ - start_);
  end_ = std::fread(buffer_.data(), 1, wanted, file_);
  if (end_ == 0) {
    read_failed_ = std::ferror(file_) != 0;
    size_ = start_;  // the file ended (or could not be read) before its size: what it held is all
    return false;
  }
  return true;
}

const std::uint8_t* ByteSource::take(std::size_t count, std::size_t& taken) {
  taken = 0;
  if (at_ == end_ && !refill()) return nullptr;
  taken = std::min(count, end_ - at_);
  const std::uint8_t* here = data_ + at_;
  at_ += taken;
  return here;
}

std::size_t ByteSource::read(std::uint8_t* out, std::size_t count) {
  std::size_t done = 0;
  while (done < count) {
    std::size_t taken = 0;
    const std::uint8_t* here = take(count - done, taken);
    if (taken == 0) break;
    std::memcpy(out + done, here, taken);
    done += taken;
  }
  return done;
}

std::size_t ByteSource::skip(std::size_t count) {
  std::size_t done = 0;
  while (done < count) {
    std::size_t taken = 0;
    take(count - done, taken);
    if (taken == 0) break;
    done += taken;
  }
  return done;
}

}  // namespace fieldline::io::detail
