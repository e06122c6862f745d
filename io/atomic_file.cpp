#include "atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <streambuf>
#include <string>

#include "core/str.hpp"

namespace hexc::io {

namespace {

/// An output streambuf over a POSIX file descriptor, so the caller's bytes stream straight to the file
/// (no second copy of a large mesh in memory). Remembers the first errno of a failed write(2).
class FdStreambuf final : public std::streambuf {
public:
    explicit FdStreambuf(int fd) : fd_(fd) { setp(buf_.data(), buf_.data() + buf_.size()); }
    FdStreambuf(const FdStreambuf&) = delete;
    FdStreambuf& operator=(const FdStreambuf&) = delete;

    /// errno of the first failed write, or 0.
    [[nodiscard]] int error() const { return err_; }

protected:
    int_type overflow(int_type ch) override {
        if (!drain()) return traits_type::eof();
        if (!traits_type::eq_int_type(ch, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(ch);
            pbump(1);
        }
        return traits_type::not_eof(ch);
    }
    int sync() override { return drain() ? 0 : -1; }

private:
    /// Post: the buffer is empty and every byte reached the kernel, or error() != 0.
    bool drain() {
        const char* p = pbase();
        const char* const end = pptr();
        while (p < end && err_ == 0) {
            const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(end - p));
            if (n >= 0) {
                p += n;
            } else if (errno != EINTR) {
                err_ = errno;
            }
        }
        setp(buf_.data(), buf_.data() + buf_.size());
        return err_ == 0;
    }

    int fd_;
    int err_ = 0;
    std::array<char, 1 << 16> buf_{};
};

/// The temporary file: closed and unlinked on destruction unless release()d after the rename.
class TempFile {
public:
    TempFile() = default;
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    ~TempFile() {
        if (fd >= 0) ::close(fd);
        if (!path.empty()) ::unlink(path.c_str());
    }
    /// Closes the descriptor; returns 0 or the errno of close(2) (which can report a deferred write error).
    int close() {
        const int rc = ::close(fd);
        fd = -1;
        return rc == 0 ? 0 : errno;
    }
    void release() { path.clear(); }

    std::string path;
    int fd = -1;
};

[[noreturn]] void fail(const std::filesystem::path& target, const std::string& what) {
    throw std::runtime_error(str("cannot write '", target.string(), "': ", what));
}

[[noreturn]] void fail_errno(const std::filesystem::path& target, const std::string& step, int err) {
    fail(target, str(step, ": ", std::strerror(err)));
}

/// Creates a fresh file ".<name>.tmp.<pid>.<n>" beside target. O_EXCL plus a per-process counter makes the
/// name unique among concurrent writers (threads or processes); the mode 0666 lets the umask decide.
void create_temp(const std::filesystem::path& target, TempFile& tmp) {
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path dir = target.parent_path();
    for (int attempt = 0; attempt < 100; ++attempt) {
        const std::string name =
            str(".", target.filename().string(), ".tmp.", ::getpid(), ".", counter.fetch_add(1));
        const std::string p = (dir / name).string();
        const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            tmp.fd = fd;
            tmp.path = p;
            return;
        }
        const int err = errno;  // NB: read before building the message, which may clobber errno
        if (err != EEXIST)
            fail_errno(target, str("cannot create a temporary file in '", dir.empty() ? "." : dir.string(), "'"), err);
    }
    fail(target, "no unused temporary file name");
}

/// Best effort: makes the rename itself durable. The file is already complete and in place, so a failure
/// here does not make the output wrong, only possibly lost on a power cut; it is not reported.
void sync_directory(const std::filesystem::path& target) {
    const std::filesystem::path dir = target.parent_path().empty() ? "." : target.parent_path();
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    (void)::fsync(fd);
    ::close(fd);
}

}  // namespace

void write_file_atomically(const std::filesystem::path& target, const std::function<void(std::ostream&)>& write) {
    if (target.filename().empty()) fail(target, "the path names no file");
    TempFile tmp;
    create_temp(target, tmp);
    {
        FdStreambuf buf(tmp.fd);
        std::ostream os(&buf);
        try {
            write(os);
        } catch (const std::exception& e) {
            // Keep the writer's exception reachable via std::rethrow_if_nested for callers that care.
            std::throw_with_nested(std::runtime_error(str("cannot write '", target.string(), "': ", e.what())));
        }
        os.flush();
        if (buf.error() != 0) fail_errno(target, "write", buf.error());
        if (!os) fail(target, "the output stream failed");
    }
    if (::fsync(tmp.fd) != 0) {
        const int err = errno;
        fail_errno(target, "fsync", err);
    }
    if (const int err = tmp.close(); err != 0) fail_errno(target, "close", err);
    if (::rename(tmp.path.c_str(), target.c_str()) != 0) {
        const int err = errno;
        fail_errno(target, "rename", err);
    }
    tmp.release();
    sync_directory(target);
}

void write_file_atomically(const std::filesystem::path& target, std::string_view content) {
    write_file_atomically(target, [&](std::ostream& os) { os.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

}  // namespace hexc::io
