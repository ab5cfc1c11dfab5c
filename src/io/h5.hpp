// A thin layer over the HDF5 C library: files, groups, datasets and attributes as RAII
// handles that throw runout::Error(Exit::io) naming the file and object on failure, and the
// archive (core/archive.hpp) as a file of datasets. The serial HDF5 library is not thread
// safe: every call here takes one process-wide lock.
#pragma once
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "core/archive.hpp"

namespace runout::io {

// the lock every HDF5 call of the process holds
std::recursive_mutex& h5_mutex();

// An owned hid_t of any kind (file, group, dataset, dataspace, type, property list).
class H5Handle {
 public:
  H5Handle() = default;
  explicit H5Handle(std::int64_t id) : id_(id) {}
  H5Handle(H5Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  H5Handle& operator=(H5Handle&& o) noexcept;
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  ~H5Handle();
  std::int64_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void close();
  // give up ownership without closing
  std::int64_t release() {
    const auto id = id_;
    id_ = -1;
    return id;
  }

 private:
  std::int64_t id_ = -1;
};

// An HDF5 file.
class H5File {
 public:
  // create (truncating) or open; Error(Exit::io) naming the path when that fails
  static H5File create(const std::string& path);
  static H5File open(const std::string& path, bool writable);
  const std::string& path() const { return path_; }
  std::int64_t id() const { return file_.id(); }
  void flush();
  void close();

  // groups: every parent of a path is created as needed
  void make_groups(const std::string& path);
  bool exists(const std::string& path) const;
  void remove(const std::string& path);  // unlink an object (the space is reused later)
  std::vector<std::string> children(const std::string& group) const;

  // a whole 1D dataset (optionally 2D: dims {ny, nx}), gzip level `compress` (0: none),
  // chunked when compressed
  template <class T>
  void write(const std::string& path, const std::vector<T>& v, const std::vector<std::uint64_t>& dims = {},
             int compress = 0) { write_raw(path, Archive::type_of<T>(), v.data(), v.size(), dims, compress); }
  void write_raw(const std::string& path, Archive::Type t, const void* data, std::size_t n,
                 const std::vector<std::uint64_t>& dims, int compress);
  // an extendible 1D dataset of doubles (chunked, unlimited): create empty, append, shrink
  void create_series(const std::string& path, const std::string& units);
  void append(const std::string& path, const std::vector<double>& values);
  void resize(const std::string& path, std::uint64_t n);
  std::uint64_t length(const std::string& path) const;
  // read a whole dataset of doubles (any dimensionality, flattened)
  std::vector<double> read_doubles(const std::string& path) const;
  std::vector<float> read_floats(const std::string& path) const;
  std::vector<std::uint64_t> dims(const std::string& path) const;
  // string datasets and attributes
  void write_text(const std::string& path, const std::string& text);
  std::string read_text(const std::string& path) const;
  void set_attr(const std::string& object, const std::string& name, const std::string& value);
  void set_attr(const std::string& object, const std::string& name, double value);
  std::string attr_text(const std::string& object, const std::string& name) const;
  double attr_double(const std::string& object, const std::string& name) const;
  bool has_attr(const std::string& object, const std::string& name) const;

 private:
  std::string path_;
  H5Handle file_;
};

// Write every entry of an archive as a dataset (entry names are the dataset paths),
// atomically: a temporary file beside `path`, flushed and synced, renamed over it. A kill at
// any moment leaves either the old file or the new one.
void write_archive(const std::string& path, const Archive& a, const std::vector<std::pair<std::string, std::string>>& attrs = {});
// Read every dataset of a file into an archive; Error(Exit::io) naming the file when it is
// missing, not HDF5 or damaged.
Archive read_archive(const std::string& path);

}  // namespace runout::io
