#include "sightline/io.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "sightline/types.hpp"

namespace sightline {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what, int err) {
  throw Error("cannot write " + path.string() + ": " + what + ": " + std::strerror(err));
}

// Closes the descriptor and removes the temporary file unless committed.
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::filesystem::path& target)
      : name_(target.string() + ".XXXXXX.tmp") {
    fd_ = ::mkstemps(name_.data(), 4);
    if (fd_ < 0) fail(target, "cannot create a temporary file beside it", errno);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(name_.c_str());
  }
  int fd() const { return fd_; }
  const std::string& name() const { return name_; }
  void close(const std::filesystem::path& target) {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail(target, "close failed", errno);
  }
  void committed() { committed_ = true; }

 private:
  std::string name_;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes) {
  if (path.empty()) throw Error("write_file_atomically: path is empty");
  TemporaryFile tmp(path);
  const std::byte* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(tmp.fd(), p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "write failed", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(tmp.fd()) != 0) fail(path, "fsync failed", errno);
  // mkstemps creates the file 0600: keep the mode of the file being replaced, else rw-r--r--
  // (umask is process-wide state, not something a library may toggle).
  struct stat existing {};
  ::fchmod(tmp.fd(), ::stat(path.c_str(), &existing) == 0 ? existing.st_mode & 07777 : 0644);
  tmp.close(path);
  if (::rename(tmp.name().c_str(), path.c_str()) != 0) fail(path, "rename failed", errno);
  tmp.committed();
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  write_file_atomically(path, std::as_bytes(std::span(text.data(), text.size())));
}

void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.empty())
    throw Error("write_image_atomically: image for " + path.string() + " is empty");
  const std::string ext = path.extension().string();
  if (ext.empty())
    throw Error("cannot write " + path.string() + ": no extension to choose an image format");
  std::vector<std::uint8_t> encoded;
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, encoded);
  } catch (const cv::Exception& e) {
    throw Error("cannot write " + path.string() + ": " + e.what());
  }
  if (!ok)
    throw Error("cannot write " + path.string() + ": OpenCV cannot encode '" + ext + "' images");
  write_file_atomically(path, std::as_bytes(std::span(encoded.data(), encoded.size())));
}

}  // namespace sightline
