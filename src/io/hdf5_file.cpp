#include "jamrheo/io/hdf5_file.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "jamrheo/core/error.hpp"

namespace jamrheo::io {
namespace {

/// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  Closer closer_;
};

void silence_hdf5() {
  static const bool once = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)once;
}

hid_t fid(std::int64_t f) { return static_cast<hid_t>(f); }

template <class T>
hid_t native_type();
template <>
hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}

template <class T>
void write_dataset(const Hdf5File& f, std::int64_t file, const std::string& name, const std::vector<T>& data,
                   const std::vector<std::uint64_t>& dims) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  Handle space(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), H5Sclose);
  Handle ds(H5Dcreate2(fid(file), name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  if (!space.ok() || !ds.ok() ||
      (!data.empty() && H5Dwrite(ds.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0))
    throw FileError(fmt::format("{}: cannot write dataset '{}'", f.path(), name));
}

template <class T>
std::vector<T> read_dataset(const Hdf5File& f, std::int64_t file, const std::string& name,
                            std::vector<std::uint64_t>* dims) {
  Handle ds(H5Dopen2(fid(file), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw FileError(fmt::format("{}: dataset '{}' is missing", f.path(), name));
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw FileError(fmt::format("{}: dataset '{}' is unreadable", f.path(), name));
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  // A corrupted dataspace can claim any size: no dataset of ours holds more than the file has bytes.
  hsize_t file_bytes = 0;
  H5Fget_filesize(fid(file), &file_bytes);
  const std::size_t limit = static_cast<std::size_t>(file_bytes) / sizeof(T);
  std::size_t n = 1;
  for (auto x : d) {
    if (x != 0 && n > limit / static_cast<std::size_t>(x))
      throw FileError(
          fmt::format("{}: dataset '{}' claims more values than the file holds (corrupted)", f.path(), name));
    n *= static_cast<std::size_t>(x);
  }
  std::vector<T> out(n);
  if (n > 0 && H5Dread(ds.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw FileError(fmt::format("{}: dataset '{}' is unreadable (truncated file?)", f.path(), name));
  if (dims != nullptr) dims->assign(d.begin(), d.end());
  return out;
}

Handle open_object(const Hdf5File& f, std::int64_t file, const std::string& object) {
  const hid_t id = H5Oopen(fid(file), object.c_str(), H5P_DEFAULT);
  if (id < 0) throw FileError(fmt::format("{}: object '{}' is missing", f.path(), object));
  return Handle(id, H5Oclose);
}

template <class T>
void set_scalar_attr(const Hdf5File& f, std::int64_t file, const std::string& object, const std::string& name,
                     T value) {
  Handle obj = open_object(f, file, object);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(obj.get(), name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.ok() || H5Awrite(a.get(), native_type<T>(), &value) < 0)
    throw FileError(fmt::format("{}: cannot write attribute '{}' of '{}'", f.path(), name, object));
}

template <class T>
T get_scalar_attr(const Hdf5File& f, std::int64_t file, const std::string& object, const std::string& name) {
  Handle obj = open_object(f, file, object);
  Handle a(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  T value{};
  if (!a.ok() || H5Aread(a.get(), native_type<T>(), &value) < 0)
    throw FileError(fmt::format("{}: attribute '{}' of '{}' is missing or unreadable", f.path(), name, object));
  return value;
}

// Every file jamrheo writes starts with a user block (which HDF5 skips and h5py ignores) that,
// once the file is closed, holds a checksum of the rest: "jamrheo-checksum fnv1a-64 <hex>
// length <bytes>". A file that fails it is refused before HDF5 parses a byte of it, since
// HDF5 (1.10) can crash or hang on corrupted metadata. Files without one (other tools') are
// opened as they are.
constexpr std::size_t kUserBlock = 512;
constexpr char kSeal[] = "jamrheo-checksum fnv1a-64 ";

std::uint64_t fnv1a(std::FILE* f) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  static thread_local unsigned char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0)
    for (std::size_t k = 0; k < n; ++k) h = (h ^ buf[k]) * 0x100000001b3ULL;
  return h;
}

/// Writes the checksum of bytes [kUserBlock, end) into the user block.
void seal(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r+b");
  if (!f) throw FileError(fmt::format("{}: cannot reopen the file to seal it ({})", path, std::strerror(errno)));
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  std::fseek(f, static_cast<long>(kUserBlock), SEEK_SET);
  const std::uint64_t h = fnv1a(f);
  const std::string head =
      fmt::format("{}{:016x} length {}\n", kSeal, h, static_cast<std::uint64_t>(size) - kUserBlock);
  std::fseek(f, 0, SEEK_SET);
  const bool ok = std::fwrite(head.data(), 1, head.size(), f) == head.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !ok)
    throw FileError(fmt::format("{}: cannot write the output ({})", path, std::strerror(err)));
}

/// Checks the seal of a file jamrheo wrote; files without one pass.
void check_seal(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return;  // H5Fis_hdf5 says why
  char head[kUserBlock] = {};
  const std::size_t got = std::fread(head, 1, kUserBlock - 1, f);
  const std::string h(head, got);
  if (h.compare(0, sizeof(kSeal) - 1, kSeal) != 0) {
    std::fclose(f);
    return;
  }
  unsigned long long want = 0, length = 0;
  const bool parsed = std::sscanf(h.c_str() + sizeof(kSeal) - 1, "%16llx length %llu", &want, &length) == 2;
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  std::fseek(f, static_cast<long>(kUserBlock), SEEK_SET);
  const std::uint64_t have = fnv1a(f);
  std::fclose(f);
  if (!parsed || size < static_cast<long>(kUserBlock) || static_cast<unsigned long long>(size) - kUserBlock != length)
    throw FileError(
        fmt::format("{}: the file is cut short or extended ({} bytes, its checksum covers {}): it is corrupted and "
                    "left as it is (if it was changed on purpose with another HDF5 tool, blank the seal: dd "
                    "if=/dev/zero of={} bs=64 count=1 conv=notrunc)",
                    path, size, length + kUserBlock, path));
  if (have != want)
    throw FileError(fmt::format(
        "{}: the file is corrupted (its checksum does not match: bytes were changed); it is left as it is (if it "
        "was changed on purpose with another HDF5 tool, blank the seal: dd if=/dev/zero of={} bs=64 count=1 "
        "conv=notrunc)",
        path, path));
}

}  // namespace

Hdf5File::Hdf5File(const std::string& path, Mode mode) : path_(path) {
  silence_hdf5();
  if (mode == Mode::kCreate) {
    Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_userblock(fcpl.get(), kUserBlock);
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT);
    if (file_ < 0)
      throw FileError(fmt::format("{}: cannot create the file (does its folder exist and is it writable?)", path));
  } else {
    check_seal(path);
    if (H5Fis_hdf5(path.c_str()) <= 0)
      throw FileError(fmt::format("{}: not a readable HDF5 file (missing, truncated or of another format)", path));
    file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file_ < 0) throw FileError(fmt::format("{}: cannot open the file", path));
  }
}

Hdf5File::~Hdf5File() {
  if (file_ >= 0) H5Fclose(fid(file_));
}

void Hdf5File::close() {
  if (file_ < 0) return;
  errno = 0;
  const herr_t flushed = H5Fflush(fid(file_), H5F_SCOPE_LOCAL);
  const int err = errno;
  const herr_t closed = H5Fclose(fid(file_));
  file_ = -1;
  if (flushed < 0 || closed < 0)
    throw FileError(fmt::format("{}: cannot write the output ({})", path_,
                                err != 0 ? std::strerror(err) : "the file system refused the data"));
  seal(path_);
}

bool Hdf5File::exists(const std::string& object) const {
  if (object == "/") return true;
  // Check each level so a missing parent is not an error.
  std::size_t pos = 0;
  while ((pos = object.find('/', pos + 1)) != std::string::npos) {
    if (H5Lexists(fid(file_), object.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return H5Lexists(fid(file_), object.c_str(), H5P_DEFAULT) > 0;
}

void Hdf5File::create_group(const std::string& group) {
  Handle g(H5Gcreate2(fid(file_), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.ok()) throw FileError(fmt::format("{}: cannot create group '{}'", path_, group));
}

void Hdf5File::write(const std::string& name, const std::vector<double>& data, const std::vector<std::uint64_t>& dims,
                     const std::string& units, const std::string& description) {
  write_dataset(*this, file_, name, data, dims);
  if (!units.empty()) set_attr(name, "units", units);
  if (!description.empty()) set_attr(name, "description", description);
}

void Hdf5File::write(const std::string& name, const std::vector<std::int64_t>& data,
                     const std::vector<std::uint64_t>& dims, const std::string& units, const std::string& description) {
  write_dataset(*this, file_, name, data, dims);
  if (!units.empty()) set_attr(name, "units", units);
  if (!description.empty()) set_attr(name, "description", description);
}

std::vector<double> Hdf5File::read_doubles(const std::string& name, std::vector<std::uint64_t>* dims) const {
  return read_dataset<double>(*this, file_, name, dims);
}
std::vector<std::int64_t> Hdf5File::read_ints(const std::string& name, std::vector<std::uint64_t>* dims) const {
  return read_dataset<std::int64_t>(*this, file_, name, dims);
}

void Hdf5File::set_attr(const std::string& object, const std::string& name, double value) {
  set_scalar_attr(*this, file_, object, name, value);
}
void Hdf5File::set_attr(const std::string& object, const std::string& name, std::int64_t value) {
  set_scalar_attr(*this, file_, object, name, value);
}
void Hdf5File::set_attr(const std::string& object, const std::string& name, const std::string& value) {
  Handle obj = open_object(*this, file_, object);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  // Variable-length UTF-8, which h5py reads as str.
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* data = value.c_str();
  if (!a.ok() || H5Awrite(a.get(), type.get(), &data) < 0)
    throw FileError(fmt::format("{}: cannot write attribute '{}' of '{}'", path_, name, object));
}

void Hdf5File::set_attr(const std::string& object, const std::string& name, const std::vector<std::int64_t>& values) {
  Handle obj = open_object(*this, file_, object);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a(H5Acreate2(obj.get(), name.c_str(), H5T_NATIVE_INT64, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.ok() || H5Awrite(a.get(), H5T_NATIVE_INT64, values.data()) < 0)
    throw FileError(fmt::format("{}: cannot write attribute '{}' of '{}'", path_, name, object));
}

void Hdf5File::set_attr(const std::string& object, const std::string& name, const std::vector<std::string>& values) {
  Handle obj = open_object(*this, file_, object);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  std::vector<const char*> data;
  data.reserve(values.size());
  for (const auto& v : values) data.push_back(v.c_str());
  if (!a.ok() || H5Awrite(a.get(), type.get(), data.data()) < 0)
    throw FileError(fmt::format("{}: cannot write attribute '{}' of '{}'", path_, name, object));
}

bool Hdf5File::has_attr(const std::string& object, const std::string& name) const {
  if (!exists(object)) return false;
  Handle obj = open_object(*this, file_, object);
  return H5Aexists(obj.get(), name.c_str()) > 0;
}
double Hdf5File::attr_double(const std::string& object, const std::string& name) const {
  return get_scalar_attr<double>(*this, file_, object, name);
}
std::int64_t Hdf5File::attr_int(const std::string& object, const std::string& name) const {
  return get_scalar_attr<std::int64_t>(*this, file_, object, name);
}
std::string Hdf5File::attr_string(const std::string& object, const std::string& name) const {
  Handle obj = open_object(*this, file_, object);
  Handle a(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!a.ok()) throw FileError(fmt::format("{}: attribute '{}' of '{}' is missing", path_, name, object));
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw FileError(fmt::format("{}: attribute '{}' of '{}' is not a string", path_, name, object));
  if (H5Tis_variable_str(type.get()) > 0) {
    char* buf = nullptr;
    if (H5Aread(a.get(), type.get(), &buf) < 0 || buf == nullptr)
      throw FileError(fmt::format("{}: attribute '{}' of '{}' is unreadable", path_, name, object));
    std::string s(buf);
    H5free_memory(buf);
    return s;
  }
  const std::size_t n = H5Tget_size(type.get());
  std::string s(n, '\0');
  if (H5Aread(a.get(), type.get(), s.data()) < 0)
    throw FileError(fmt::format("{}: attribute '{}' of '{}' is unreadable", path_, name, object));
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::vector<std::string> Hdf5File::attr_strings(const std::string& object, const std::string& name) const {
  Handle obj = open_object(*this, file_, object);
  Handle a(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!a.ok()) throw FileError(fmt::format("{}: attribute '{}' of '{}' is missing", path_, name, object));
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0 ||
      H5Sget_simple_extent_ndims(space.get()) != 1)
    throw FileError(fmt::format("{}: attribute '{}' of '{}' is not a list of strings", path_, name, object));
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  std::vector<char*> buf(static_cast<std::size_t>(n), nullptr);
  if (n > 0 && H5Aread(a.get(), type.get(), buf.data()) < 0)
    throw FileError(fmt::format("{}: attribute '{}' of '{}' is unreadable", path_, name, object));
  std::vector<std::string> out;
  out.reserve(buf.size());
  for (char* b : buf) {
    out.emplace_back(b ? b : "");
    if (b) H5free_memory(b);
  }
  return out;
}

}  // namespace jamrheo::io
