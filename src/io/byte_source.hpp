#pragma once
// The bytes of an image file, read in order, either from memory or from an open file through one
// fixed buffer. Decoding from a path never holds the whole file: issue 13's bound (no input file
// allocates more than 4x its decoded size) must hold for files that are larger than what they
// decode to, such as an ASCII PNM (up to four bytes per sample) or a JPEG or PNG with large
// metadata segments.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace fieldline::io::detail {

/// Closes a FILE owned by a std::unique_ptr.
struct FileClose {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

class ByteSource {
 public:
  /// The caller's bytes; nothing is copied.
  ByteSource(const std::uint8_t* bytes, std::size_t size) : data_(bytes), size_(size), end_(size) {}
  static constexpr std::size_t kFileBufferBytes = 64 << 10;
  /// A file buffer holds at least this much, so that the format can be told from the first bytes.
  static constexpr std::size_t kMinBufferBytes = 16;

  /// `size` bytes of an open file, from its current position, through a buffer of `buffer_bytes`
  /// (at least kMinBufferBytes; the fuzz target makes it small, so that every reader meets its
  /// boundaries). A file that holds fewer bytes than `size` (it shrank since its size was read)
  /// ends early: its readers see a truncated file.
  ByteSource(std::FILE* file, std::size_t size, std::size_t buffer_bytes = kFileBufferBytes);

  /// Every byte the source holds, read or not.
  std::size_t size() const { return size_; }
  std::size_t position() const { return start_ + at_; }
  std::size_t remaining() const { return size_ - position(); }

  /// The next byte without consuming it, or -1 at the end.
  int peek() {
    if (at_ == end_ && !refill()) return -1;
    return data_[at_];
  }
  /// The next byte, or -1 at the end.
  int next() {
    if (at_ == end_ && !refill()) return -1;
    return data_[at_++];
  }
  /// Copies up to `count` bytes to `out`; returns how many there were.
  std::size_t read(std::uint8_t* out, std::size_t count);
  /// Skips up to `count` bytes; returns how many there were.
  std::size_t skip(std::size_t count);
  /// The bytes from the position to the end of what is in memory now, at most `count`, consumed:
  /// for decoders that take a buffer at a time (libjpeg's source manager, a FILE's read function).
  /// Empty only at the end.
  const std::uint8_t* take(std::size_t count, std::size_t& taken);
  /// The bytes from the position that are in memory now, not consumed: at the start of a source,
  /// at least min(size(), kMinBufferBytes) (enough to recognise the format).
  const std::uint8_t* look_ahead(std::size_t& count) {
    count = peek() < 0 ? 0 : end_ - at_;
    return data_ + at_;
  }
  /// Whether the file could not be read (an I/O error, not its end): what looked like a
  /// truncated file is then a read error.
  bool read_failed() const { return read_failed_; }

 private:
  bool refill();

  std::FILE* file_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t start_ = 0;  // the file offset (from the source's start) of data_[0]
  std::size_t at_ = 0;     // the next byte in data_
  std::size_t end_;        // bytes valid in data_
  bool read_failed_ = false;
};

}  // namespace fieldline::io::detail
