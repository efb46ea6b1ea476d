#pragma once
// RAII over the HDF5 C API. The only code in the project that includes <hdf5.h>. Every failure
// becomes a FileError naming the file and the object.
#include <cstdint>
#include <string>
#include <vector>

namespace jamrheo::io {

class Hdf5File {
 public:
  enum class Mode { kRead, kCreate };
  Hdf5File(const std::string& path, Mode mode);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  const std::string& path() const { return path_; }
  /// Flush and close, reporting what the destructor cannot: data the file system refused (disk
  /// full, a file-size limit) is a FileError here.
  void close();
  bool exists(const std::string& object) const;
  void create_group(const std::string& group);

  /// Datasets of doubles or integers with shape `dims` (row-major); `units` and `description`
  /// become attributes when given.
  void write(const std::string& name, const std::vector<double>& data, const std::vector<std::uint64_t>& dims,
             const std::string& units = "", const std::string& description = "");
  void write(const std::string& name, const std::vector<std::int64_t>& data, const std::vector<std::uint64_t>& dims,
             const std::string& units = "", const std::string& description = "");
  std::vector<double> read_doubles(const std::string& name, std::vector<std::uint64_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_ints(const std::string& name, std::vector<std::uint64_t>* dims = nullptr) const;

  void set_attr(const std::string& object, const std::string& name, double value);
  void set_attr(const std::string& object, const std::string& name, std::int64_t value);
  void set_attr(const std::string& object, const std::string& name, const std::string& value);
  void set_attr(const std::string& object, const std::string& name, const char* value) {
    set_attr(object, name, std::string(value));
  }
  /// One-dimensional attributes (H5MD's version, a box's boundary).
  void set_attr(const std::string& object, const std::string& name, const std::vector<std::int64_t>& values);
  void set_attr(const std::string& object, const std::string& name, const std::vector<std::string>& values);
  bool has_attr(const std::string& object, const std::string& name) const;
  double attr_double(const std::string& object, const std::string& name) const;
  std::int64_t attr_int(const std::string& object, const std::string& name) const;
  std::string attr_string(const std::string& object, const std::string& name) const;
  /// A one-dimensional attribute of variable-length strings.
  std::vector<std::string> attr_strings(const std::string& object, const std::string& name) const;

 private:
  std::string path_;
  std::int64_t file_ = -1;
};

}  // namespace jamrheo::io
