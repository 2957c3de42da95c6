#include "winnav/features/FeatureStore.h"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"

// Present only in sanitizer builds.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

namespace winnav::features {

InMemoryStore::InMemoryStore(int32_t dim, std::string source) : dim_(dim), source_(std::move(source)) {
  WINNAV_CHECK(dim > 0 && dim <= (1 << 20), source_, ": feature size must be 1..2^20, got ", dim);
}

void InMemoryStore::put(const std::string& key, const std::vector<float>& values,
                        const std::vector<float>& depthM) {
  const size_t n = static_cast<size_t>(kNumViews) * dim_;
  WINNAV_CHECK(values.size() == n, source_, ": key '", key, "': expected 36 x ", dim_, " = ", n,
               " values, got ", values.size());
  WINNAV_CHECK(depthM.empty() || depthM.size() == static_cast<size_t>(kNumViews), source_,
               ": key '", key, "': depth summary must have 36 values, got ", depthM.size());
  for (size_t i = 0; i < values.size(); ++i) {
    WINNAV_CHECK(std::isfinite(values[i]), source_, ": key '", key, "': feature [", i / dim_,
                 ", ", i % dim_, "] is ", values[i]);
  }
  for (size_t i = 0; i < depthM.size(); ++i) {
    WINNAV_CHECK(std::isfinite(depthM[i]) && depthM[i] >= 0, source_, ": key '", key,
                 "': depth [", i, "] is ", depthM[i]);
  }
  auto it = index_.find(key);
  size_t offset = 0;
  if (it == index_.end()) {
    offset = values_.size() / n;
    values_.insert(values_.end(), values.begin(), values.end());
    depth_.resize(depth_.size() + kNumViews, 0.f);
    index_.emplace(key, Entry{offset, !depthM.empty()});
  } else {
    offset = it->second.offset;
    std::copy(values.begin(), values.end(), values_.begin() + static_cast<std::ptrdiff_t>(offset * n));
    it->second.hasDepth = !depthM.empty();
  }
  if (!depthM.empty()) {
    std::copy(depthM.begin(), depthM.end(), depth_.begin() + static_cast<std::ptrdiff_t>(offset * kNumViews));
  }
}

const float* InMemoryStore::features(const std::string& key) const {
  const auto it = index_.find(key);
  WINNAV_CHECK(it != index_.end(), source_, ": no features for key '", key, "'");
  return values_.data() + it->second.offset * static_cast<size_t>(kNumViews) * dim_;
}

const float* InMemoryStore::depthM(const std::string& key) const {
  const auto it = index_.find(key);
  WINNAV_CHECK(it != index_.end(), source_, ": no features for key '", key, "'");
  return it->second.hasDepth ? depth_.data() + it->second.offset * kNumViews : nullptr;
}

std::vector<std::string> InMemoryStore::keys() const {
  std::vector<std::string> out;
  out.reserve(index_.size());
  for (const auto& kv : index_) out.push_back(kv.first);
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// RAII for HDF5 handles.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  /// Closes now; false when the close failed (for a file: its last writes did not land).
  bool closeNow() {
    const hid_t id = id_;
    id_ = -1;
    return id < 0 || close_(id) >= 0;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void quietHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::vector<std::string> datasetNames(hid_t group) {
  std::vector<std::string> names;
  H5Literate(
      group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t g, const char* name, const H5L_info_t*, void* data) -> herr_t {
        H5O_info_t info;
        if (H5Oget_info_by_name(g, name, &info, H5P_DEFAULT) >= 0 && info.type == H5O_TYPE_DATASET) {
          static_cast<std::vector<std::string>*>(data)->push_back(name);
        }
        return 0;
      },
      &names);
  return names;
}

// What libhdf5 itself does not check before it reads (a damaged file can make it copy from
// address 0): float32 or float64 values; compact or contiguous storage holding exactly the
// declared values, inside the file; chunked storage only with the common filters.
void checkStorage(hid_t ds, hid_t type, size_t count, const std::string& name, const std::string& file,
                  uintmax_t fileBytes) {
  const size_t valueBytes = H5Tget_size(type);
  WINNAV_CHECK(valueBytes == 2 || valueBytes == 4 || valueBytes == 8, file, ": key '", name, "': floats of ",
               valueBytes, " bytes (expected float16, float32 or float64)");
  Handle dcpl(H5Dget_create_plist(ds), H5Pclose);
  WINNAV_CHECK(dcpl.ok(), file, ": key '", name, "': cannot read the storage properties");
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_CHUNKED) {
    for (int k = 0, n = H5Pget_nfilters(dcpl.get()); k < n; ++k) {
      size_t cdValues = 0;  // the filter's parameters are not needed, only its id
      const H5Z_filter_t filter =
          H5Pget_filter2(dcpl.get(), static_cast<unsigned>(k), nullptr, &cdValues, nullptr, 0, nullptr, nullptr);
      WINNAV_CHECK(filter == H5Z_FILTER_DEFLATE || filter == H5Z_FILTER_SHUFFLE || filter == H5Z_FILTER_FLETCHER32,
                   file, ": key '", name, "': storage filter ", static_cast<int>(filter),
                   " is not supported (gzip, shuffle and fletcher32 are)");
    }
    return;
  }
  WINNAV_CHECK(layout == H5D_COMPACT || layout == H5D_CONTIGUOUS, file, ": key '", name, "': storage layout ",
               static_cast<int>(layout), " is not supported (compact, contiguous or chunked)");
  const hsize_t stored = H5Dget_storage_size(ds);
  WINNAV_CHECK(stored != 0 || count == 0, file, ": key '", name, "': never written (no values stored)");
  WINNAV_CHECK(stored == count * valueBytes, file, ": key '", name, "': ", stored, " bytes stored for ", count,
               " values of ", valueBytes, " bytes (damaged file?)");
  if (layout == H5D_CONTIGUOUS) {
    const haddr_t offset = H5Dget_offset(ds);
    WINNAV_CHECK(offset != HADDR_UNDEF && offset <= fileBytes && stored <= fileBytes - offset, file,
                 ": key '", name, "': its values lie outside the file (truncated or damaged?)");
  }
}

std::string shapeText(const std::vector<hsize_t>& dims) {
  std::string text = "[" + std::to_string(dims[0]);
  for (size_t i = 1; i < dims.size(); ++i) text += ", " + std::to_string(dims[i]);
  return text + "]";
}

// The depth summary of key `name` from its open dataset `ds`: the attribute kDepthAttribute,
// float [36] (the values sit in the dataset's header, so the metadata walk reads them too).
// Empty when it has none.
std::vector<float> readDepthAttribute(hid_t ds, const std::string& name, const std::string& file) {
  const htri_t exists = H5Aexists(ds, kDepthAttribute);
  WINNAV_CHECK(exists >= 0, file, ": key '", name, "': cannot list its attributes");
  if (exists == 0) return {};
  const std::string where = file + ": key '" + name + "': attribute '" + kDepthAttribute + "'";
  Handle attr(H5Aopen(ds, kDepthAttribute, H5P_DEFAULT), H5Aclose);
  WINNAV_CHECK(attr.ok(), where, ": cannot open it");
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  WINNAV_CHECK(type.ok() && H5Tget_class(type.get()) == H5T_FLOAT, where, ": not floating point");
  const size_t valueBytes = H5Tget_size(type.get());
  WINNAV_CHECK(valueBytes == 4 || valueBytes == 8, where, ": floats of ", valueBytes, " bytes (expected float32 or float64)");
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  WINNAV_CHECK(space.ok(), where, ": cannot read its shape");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 0};
  if (rank == 1) H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  WINNAV_CHECK(rank == 1 && dims[0] == static_cast<hsize_t>(kNumViews), where, ": shape must be [36]");
  std::vector<float> depth(static_cast<size_t>(kNumViews));
  WINNAV_CHECK(H5Aread(attr.get(), H5T_NATIVE_FLOAT, depth.data()) >= 0, where, ": read failed");
  return depth;
}

// Checks a float dataset of rank 1 or 2 and returns its dims; with `out`, also reads its values;
// with `depth`, its depth attribute (readDepthAttribute), whether or not values are read.
std::vector<hsize_t> readFloats(hid_t parent, const std::string& name, const std::string& file,
                                uintmax_t fileBytes, std::vector<float>* out, std::vector<float>* depth = nullptr) {
  Handle ds(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  WINNAV_CHECK(ds.ok(), file, ": key '", name, "': cannot open dataset");
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  WINNAV_CHECK(H5Tget_class(type.get()) == H5T_FLOAT, file, ": key '", name,
               "': dataset is not floating point");
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  WINNAV_CHECK(rank >= 1 && rank <= 2, file, ": key '", name, "': rank ", rank, " (expected [36, D])");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  // Check the declared size before allocating for it: a tiny file can declare [36, 1e12].
  WINNAV_CHECK(dims.back() <= (hsize_t{1} << 20) && dims.front() <= 1024, file, ": key '", name, "': shape ",
               shapeText(dims), " is too large (expected [36, D] with D <= 2^20)");
  size_t count = 1;
  for (hsize_t d : dims) count *= d;
  checkStorage(ds.get(), type.get(), count, name, file, fileBytes);
  if (depth != nullptr) *depth = readDepthAttribute(ds.get(), name, file);
  if (out == nullptr) return dims;
  out->resize(count);
  // HDF5 converts float64 files to float32 on read.
  WINNAV_CHECK(H5Dread(ds.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()) >= 0,
               file, ": key '", name, "': read failed (truncated file?)");
  return dims;
}

// Opens a feature file and checks every dataset; with `values`, also reads them into a store
// (without, it returns null). The caller holds hdf5Mutex().
std::unique_ptr<InMemoryStore> readHdf5(const std::string& file, uintmax_t fileBytes, bool values) {
  WINNAV_CHECK(H5Fis_hdf5(file.c_str()) > 0, file, ": not an HDF5 file (or truncated)");
  Handle h5(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  WINNAV_CHECK(h5.ok(), file, ": cannot open as HDF5 (truncated or damaged?)");
  const std::vector<std::string> names = datasetNames(h5.get());
  WINNAV_CHECK(!names.empty(), file, ": no feature datasets at the root");
  std::unique_ptr<InMemoryStore> store;
  std::vector<float> buffer;
  std::vector<float>* into = values ? &buffer : nullptr;
  hsize_t firstDim = 0;
  std::vector<float> depth;
  for (const std::string& name : names) {
    const auto dims = readFloats(h5.get(), name, file, fileBytes, into, &depth);
    WINNAV_CHECK(dims.size() == 2 && dims[0] == static_cast<hsize_t>(kNumViews), file, ": key '",
                 name, "': shape must be [36, D], got ", shapeText(dims));
    if (firstDim == 0) firstDim = dims[1];
    WINNAV_CHECK(dims[1] == firstDim, file, ": key '", name, "': feature size ", dims[1],
                 " differs from the first key's ", firstDim);
    if (!values) continue;
    if (!store) store = std::make_unique<InMemoryStore>(static_cast<int32_t>(firstDim), file);
    store->put(name, buffer, depth);
  }
  // Files written before the depth summaries became attributes keep them in a group "/depth".
  const htri_t hasDepth = H5Lexists(h5.get(), "depth", H5P_DEFAULT);
  if (hasDepth <= 0) return store;
  Handle group(H5Gopen2(h5.get(), "depth", H5P_DEFAULT), H5Gclose);
  WINNAV_CHECK(group.ok(), file, ": '/depth' is not a group");
  for (const std::string& name : datasetNames(group.get())) {
    const auto dims = readFloats(group.get(), name, file, fileBytes, values ? &depth : nullptr);
    WINNAV_CHECK(dims.size() == 1 && dims[0] == static_cast<hsize_t>(kNumViews), file,
                 ": depth of key '", name, "': shape must be [36]");
    // datasetNames lists by name, in increasing order.
    WINNAV_CHECK(std::binary_search(names.begin(), names.end(), name), file, ": depth of key '", name,
                 "' has no features");
    if (!values) continue;
    std::vector<float> feats(store->features(name),
                             store->features(name) + static_cast<size_t>(kNumViews) * store->dim());
    store->put(name, feats, depth);
  }
  return store;
}

bool sendAll(int socket, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t sent = ::send(socket, p, n, MSG_NOSIGNAL);
    if (sent < 0 && errno == EINTR) continue;
    if (sent <= 0) return false;
    p += sent;
    n -= static_cast<size_t>(sent);
  }
  return true;
}

bool receiveAll(int socket, void* data, size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t got = ::recv(socket, p, n, 0);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    p += got;
    n -= static_cast<size_t>(got);
  }
  return true;
}

// libhdf5 trusts a file's metadata: on some damaged files it reads wild addresses and crashes
// while listing a group (fuzzing found such files), before any check of ours can run. So every
// file's metadata is first walked in a helper process, forked once and reused (a fork per file
// costs more than the walk): a crash or hang there becomes a named error here. The helper
// answers "walked" also when its walk met a named error; the real walk then reports that error.
class MetadataWalker {
 public:
  MetadataWalker() = default;
  MetadataWalker(const MetadataWalker&) = delete;
  MetadataWalker& operator=(const MetadataWalker&) = delete;
  ~MetadataWalker() { stop(); }

  /// Fails with "damaged HDF5 file" when libhdf5 crashed or hung walking `file`'s metadata.
  void check(const std::string& file, uintmax_t fileBytes) {
    const bool freshHelper = needsNewHelper();
    std::string failure = walk(file, fileBytes);
    // A helper that crashed may have been hurt by an earlier file: a fresh one decides.
    if (!failure.empty() && !freshHelper) failure = walk(file, fileBytes);
    WINNAV_CHECK(failure.empty(), file, ": damaged HDF5 file (libhdf5 ", failure, ")");
  }

 private:
  static constexpr unsigned kWalkSeconds = 300;
  // libhdf5 leaks on damaged files; a helper is replaced after this many walks.
  static constexpr int kWalksPerHelper = 1000;

  bool needsNewHelper() const { return pid_ < 0 || owner_ != ::getpid() || walks_ >= kWalksPerHelper; }

  // "" when walked, else what the helper died of.
  std::string walk(const std::string& file, uintmax_t fileBytes) {
    if (owner_ != ::getpid()) {  // inherited through a fork: the parent's helper, not ours
      if (socket_ >= 0) ::close(socket_);
      socket_ = -1;
      pid_ = -1;
    }
    if (needsNewHelper()) start(file);
    ++walks_;
    const uint64_t header[2] = {static_cast<uint64_t>(fileBytes), file.size()};
    char answer = 0;
    if (sendAll(socket_, header, sizeof header) && sendAll(socket_, file.data(), file.size()) &&
        receiveAll(socket_, &answer, 1)) {
      return {};
    }
    const int status = stop();
    if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM) {
      return "did not finish reading its metadata in " + std::to_string(kWalkSeconds) + " s";
    }
    return "crashed reading its metadata: " + (WIFSIGNALED(status) ? std::string(strsignal(WTERMSIG(status)))
                                                                     : "exit status " + std::to_string(WEXITSTATUS(status)));
  }

  void start(const std::string& file) {
    stop();
    int ends[2];
    WINNAV_CHECK(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) == 0, file,
                 ": cannot start a process to check the HDF5 metadata: ", std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(ends[0]);
      serve(ends[1]);
    }
    const int forkError = errno;
    ::close(ends[1]);
    if (pid < 0) ::close(ends[0]);
    WINNAV_CHECK(pid > 0, file, ": cannot start a process to check the HDF5 metadata: ", std::strerror(forkError));
    pid_ = pid;
    owner_ = ::getpid();
    socket_ = ends[0];
    walks_ = 0;
  }

  // Ends the helper (closing its socket makes it exit) and returns its wait status.
  int stop() {
    int status = 0;
    if (socket_ >= 0) ::close(socket_);
    if (pid_ > 0 && owner_ == ::getpid()) {
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
    socket_ = -1;
    pid_ = -1;
    return status;
  }

  // The helper: walks each file it is sent until its socket closes.
  [[noreturn]] static void serve(int socket) {
    // Quiet, with default signal actions (no sanitizer report is wanted here): under a sanitizer
    // a memory error in libhdf5 ends the helper too, without the fuzzer's death callback (which
    // would save the input as a crash of the parent's).
    const int devNull = ::open("/dev/null", O_WRONLY);
    if (devNull >= 0) {
      ::dup2(devNull, STDOUT_FILENO);
      ::dup2(devNull, STDERR_FILENO);
    }
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM, SIGINT}) std::signal(sig, SIG_DFL);
    if (__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(nullptr);
    // Only its socket stays open: a pipe or port of the parent's must close when the parent
    // closes it, not when the helper ends.
    if (socket != 3) socket = ::dup2(socket, 3);
    ::close_range(4, ~0U, 0);
    uint64_t header[2];
    while (receiveAll(socket, header, sizeof header) && header[1] <= (uint64_t{1} << 16)) {
      std::string file(header[1], '\0');
      if (!receiveAll(socket, file.data(), file.size())) break;
      ::alarm(kWalkSeconds);
      try {
        readHdf5(file, header[0], false);
      } catch (...) {
      }
      ::alarm(0);
      if (!sendAll(socket, "k", 1)) break;
    }
    ::_exit(0);
  }

  pid_t pid_ = -1;
  pid_t owner_ = -1;
  int socket_ = -1;
  int walks_ = 0;
};

// Object creation properties without modification times, so that identical stores give
// identical bytes.
hid_t untimedCreation(hid_t propertyClass) {
  const hid_t p = H5Pcreate(propertyClass);
  WINNAV_CHECK(p >= 0, "HDF5: cannot make creation properties");
  if (H5Pset_obj_track_times(p, false) < 0) {
    H5Pclose(p);
    fail("HDF5: cannot turn off modification times");
  }
  return p;
}

// A float32 dataset; with `depth`, its [36] float32 attribute kDepthAttribute.
void writeFloats(hid_t parent, const std::string& name, const float* data,
                 const std::vector<hsize_t>& dims, const std::string& file, const float* depth = nullptr) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  const Handle dcpl(untimedCreation(H5P_DATASET_CREATE), H5Pclose);
  Handle ds(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, dcpl.get(),
                       H5P_DEFAULT),
            H5Dclose);
  WINNAV_CHECK(ds.ok(), file, ": key '", name, "': cannot create dataset");
  WINNAV_CHECK(H5Dwrite(ds.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, file,
               ": key '", name, "': write failed");
  if (depth == nullptr) return;
  const hsize_t views = kNumViews;
  Handle attrSpace(H5Screate_simple(1, &views, nullptr), H5Sclose);
  Handle attr(H5Acreate2(ds.get(), kDepthAttribute, H5T_IEEE_F32LE, attrSpace.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
  WINNAV_CHECK(attr.ok() && H5Awrite(attr.get(), H5T_NATIVE_FLOAT, depth) >= 0, file, ": key '", name,
               "': cannot write its depth summary");
}

const char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64Encode(const uint8_t* data, size_t n) {
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t v = (uint32_t{data[i]} << 16) | (i + 1 < n ? uint32_t{data[i + 1]} << 8 : 0) |
                       (i + 2 < n ? uint32_t{data[i + 2]} : 0);
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += i + 1 < n ? kBase64[(v >> 6) & 63] : '=';
    out += i + 2 < n ? kBase64[v & 63] : '=';
  }
  return out;
}

bool base64Decode(const std::string& text, std::vector<uint8_t>& out) {
  int8_t table[256];
  std::memset(table, -1, sizeof table);
  for (int i = 0; i < 64; ++i) table[static_cast<uint8_t>(kBase64[i])] = static_cast<int8_t>(i);
  out.clear();
  uint32_t buffer = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    const int8_t v = table[static_cast<uint8_t>(c)];
    if (v < 0) return false;
    buffer = (buffer << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>((buffer >> bits) & 0xFF));
    }
  }
  return true;
}

std::string extensionOf(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

// Debian's HDF5 is built without thread safety: every HDF5 call of winnav goes through here.
std::mutex& hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

std::unique_ptr<InMemoryStore> loadHdf5(const std::filesystem::path& path) {
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  quietHdf5();
  const std::string file = path.string();
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_regular_file(path, ec), file, ": cannot open file");
  const uintmax_t fileBytes = std::filesystem::file_size(path, ec);
  WINNAV_CHECK(!ec, file, ": cannot read its size: ", ec.message());
  static MetadataWalker walker;
  walker.check(file, fileBytes);
  return readHdf5(file, fileBytes, true);
}

void writeHdf5(const FeatureStore& store, const std::filesystem::path& path) {
  std::string image;
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    quietHdf5();
    const std::string file = path.string();
    // The file is built in memory (HDF5's core driver, no backing store) and written by
    // writeFileAtomically: HDF5 never writes to disk itself, so a full disk cannot leave it
    // holding a half-closed file that its exit handlers then crash on.
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    WINNAV_CHECK(fapl.ok() && H5Pset_fapl_core(fapl.get(), size_t{16} << 20, false) >= 0, file,
                 ": cannot set up an in-memory HDF5 file");
    // A name no file has: HDF5 would first read an existing file of that name into memory.
    const std::string inMemory = file + ".winnav-in-memory";
    Handle h5(H5Fcreate(inMemory.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
    WINNAV_CHECK(h5.ok(), file, ": cannot create HDF5 file");
    // Only [36, D] datasets at the root, so `{k: f[k][...] for k in f}` reads every key; a
    // key's depth summary is an attribute of its dataset.
    for (const std::string& key : store.keys()) {
      writeFloats(h5.get(), key, store.features(key),
                  {static_cast<hsize_t>(kNumViews), static_cast<hsize_t>(store.dim())}, file, store.depthM(key));
    }
    WINNAV_CHECK(H5Fflush(h5.get(), H5F_SCOPE_GLOBAL) >= 0, file, ": cannot finish the HDF5 file in memory");
    const ssize_t bytes = H5Fget_file_image(h5.get(), nullptr, 0);
    WINNAV_CHECK(bytes > 0, file, ": cannot take the HDF5 file's image");
    image.resize(static_cast<size_t>(bytes));
    WINNAV_CHECK(H5Fget_file_image(h5.get(), image.data(), image.size()) == bytes, file,
                 ": cannot take the HDF5 file's image");
    WINNAV_CHECK(h5.closeNow(), file, ": closing the in-memory HDF5 file failed");
  }
  writeFileAtomically(path, image);
}

std::unique_ptr<InMemoryStore> loadTsv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  WINNAV_CHECK(in.good(), file, ": cannot open file");
  std::unique_ptr<InMemoryStore> store;
  std::string line;
  size_t lineNo = 0;
  std::vector<uint8_t> bytes;
  std::vector<float> values;
  while (getLineBounded(in, line, file, lineNo + 1)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // files written on Windows
    if (line.empty()) continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '\t')) cols.push_back(col);
    WINNAV_CHECK(cols.size() == 6, file, ": line ", lineNo, ": expected 6 tab-separated columns "
                 "(scanId, viewpointId, image_w, image_h, vfov, features), got ", cols.size());
    WINNAV_CHECK(base64Decode(cols[5], bytes), file, ": line ", lineNo,
                 ": column 'features' is not base64");
    WINNAV_CHECK(bytes.size() % (4 * kNumViews) == 0 && !bytes.empty(), file, ": line ", lineNo,
                 ": column 'features' holds ", bytes.size(), " bytes, not 36·D float32 values");
    const auto dim = static_cast<int32_t>(bytes.size() / (4 * kNumViews));
    if (!store) store = std::make_unique<InMemoryStore>(dim, file);
    WINNAV_CHECK(dim == store->dim(), file, ": line ", lineNo, ": feature size ", dim,
                 " differs from the first line's ", store->dim());
    values.resize(bytes.size() / 4);
    std::memcpy(values.data(), bytes.data(), bytes.size());
    WINNAV_CHECK(!store->contains(featureKey(cols[0], cols[1])), file, ": line ", lineNo, ": viewpoint '",
                 cols[1], "' of scan '", cols[0], "' appears twice");
    try {
      store->put(featureKey(cols[0], cols[1]), values);
    } catch (const Error& e) {
      fail(file, ": line ", lineNo, ": ", e.what());
    }
  }
  WINNAV_CHECK(store != nullptr, file, ": no rows");
  return store;
}

void writeTsv(const FeatureStore& store, const std::filesystem::path& path) {
  // The R2R TSV layout has no place for depth summaries; callers are told (see the header).
  // Streamed: a store of 10 k viewpoints x 36 x 2048 floats is 4 GB of base64.
  writeFileAtomically(path, [&](std::ostream& out) {
    for (const std::string& key : store.keys()) {
      // Viewpoint ids have no '_' in either world, so the last '_' splits scan and viewpoint.
      const auto split = key.rfind('_');
      WINNAV_CHECK(split != std::string::npos, path.string(), ": key '", key,
                   "' is not <scan>_<viewpoint>");
      const float* f = store.features(key);
      out << key.substr(0, split) << '\t' << key.substr(split + 1) << "\t640\t480\t60\t"
          << base64Encode(reinterpret_cast<const uint8_t*>(f),
                          sizeof(float) * static_cast<size_t>(kNumViews) * store.dim())
          << '\n';
    }
  });
}

size_t keysWithDepth(const FeatureStore& store) {
  size_t n = 0;
  for (const auto& key : store.keys()) n += store.depthM(key) != nullptr;
  return n;
}

void requireDepth(size_t keysWithDepth, const std::string& file) {
  WINNAV_CHECK(keysWithDepth > 0, file, ": has no depth summaries (the '", kDepthAttribute,
               "' attribute of its datasets); the Locality Predictor needs them: its egocentric mapper places each "
               "view's feature in the cells its 30 degree sector covers up to the view's depth (winnav features build "
               "writes them; agents without a predicted map take any [36, D] file)");
}

void checkStoreExtension(const std::filesystem::path& file) {
  const std::string ext = extensionOf(file);
  WINNAV_CHECK(ext == ".hdf5" || ext == ".h5" || ext == ".tsv", file.string(), ": unknown feature file type '",
               ext, "' (expected .hdf5, .h5 or .tsv)");
}

std::unique_ptr<InMemoryStore> loadStore(const std::filesystem::path& file) {
  const std::string ext = extensionOf(file);
  if (ext == ".hdf5" || ext == ".h5") return loadHdf5(file);
  if (ext == ".tsv") return loadTsv(file);
  fail(file.string(), ": unknown feature file type '", ext, "' (expected .hdf5, .h5 or .tsv)");
}

void writeStore(const FeatureStore& store, const std::filesystem::path& file) {
  const std::string ext = extensionOf(file);
  if (ext == ".hdf5" || ext == ".h5") return writeHdf5(store, file);
  if (ext == ".tsv") return writeTsv(store, file);
  fail(file.string(), ": unknown feature file type '", ext, "' (expected .hdf5, .h5 or .tsv)");
}

}  // namespace winnav::features
