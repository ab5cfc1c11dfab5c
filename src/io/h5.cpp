#include "io/h5.hpp"

#include <hdf5.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

#include "core/error.hpp"

namespace runout::io {

static_assert(sizeof(hid_t) == sizeof(std::int64_t), "hid_t is 64-bit in HDF5 1.10");

std::recursive_mutex& h5_mutex() {
  static std::recursive_mutex m;
  return m;
}

namespace {

using Lock = std::lock_guard<std::recursive_mutex>;

// HDF5 prints its own error stack by default; our messages say what failed
void quiet() {
  static const bool once = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)once;
}

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw io_error("HDF5 file '" + file + "': " + what);
}

hid_t mem_type(Archive::Type t) {
  switch (t) {
    case Archive::Type::f64: return H5T_NATIVE_DOUBLE;
    case Archive::Type::f32: return H5T_NATIVE_FLOAT;
    case Archive::Type::i64: return H5T_NATIVE_INT64;
    case Archive::Type::i32: return H5T_NATIVE_INT32;
    default: return H5T_NATIVE_UINT8;
  }
}

std::string parent_of(const std::string& path) {
  const auto k = path.rfind('/');
  return k == std::string::npos || k == 0 ? "/" : path.substr(0, k);
}

}  // namespace

H5Handle& H5Handle::operator=(H5Handle&& o) noexcept {
  if (this != &o) {
    close();
    id_ = o.id_;
    o.id_ = -1;
  }
  return *this;
}

H5Handle::~H5Handle() { close(); }

void H5Handle::close() {
  if (id_ < 0) return;
  Lock lock(h5_mutex());
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
  id_ = -1;
}

H5File H5File::create(const std::string& path) {
  Lock lock(h5_mutex());
  quiet();
  H5File f;
  f.path_ = path;
  f.file_ = H5Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  if (!f.file_.valid()) fail(path, "cannot create it (directory missing or not writable?)");
  return f;
}

H5File H5File::open(const std::string& path, bool writable) {
  Lock lock(h5_mutex());
  quiet();
  H5File f;
  f.path_ = path;
  if (!std::filesystem::exists(path)) fail(path, "does not exist");
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  const std::string size = ec ? std::string() : " (" + std::to_string(bytes) + " bytes)";
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "is damaged or truncated" + size + ": not an HDF5 file");
  f.file_ = H5Handle(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT));
  // (an HDF5 signature that the library cannot open: cut short, or overwritten, or without
  // the permission asked for)
  if (!f.file_.valid())
    fail(path, "is damaged or truncated" + size + ": HDF5 cannot open it " +
                   (writable ? "for writing (or it is not writable)" : "for reading"));
  return f;
}

void H5File::flush() {
  Lock lock(h5_mutex());
  if (file_.valid() && H5Fflush(file_.id(), H5F_SCOPE_GLOBAL) < 0) fail(path_, "flush failed (disk full?)");
}

void H5File::close() {
  Lock lock(h5_mutex());
  if (!file_.valid()) return;
  const herr_t e = H5Fclose(file_.release());
  if (e < 0) fail(path_, "closing it failed (disk full?)");
}

void H5File::make_groups(const std::string& path) {
  Lock lock(h5_mutex());
  std::size_t k = 1;
  while (k <= path.size()) {
    const auto e = path.find('/', k);
    const std::string sub = path.substr(0, e == std::string::npos ? path.size() : e);
    if (!sub.empty() && sub != "/" && H5Lexists(file_.id(), sub.c_str(), H5P_DEFAULT) <= 0) {
      H5Handle g(H5Gcreate2(file_.id(), sub.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      if (!g.valid()) fail(path_, "cannot create group '" + sub + "'");
    }
    if (e == std::string::npos) break;
    k = e + 1;
  }
}

bool H5File::exists(const std::string& path) const {
  Lock lock(h5_mutex());
  // every parent must exist for H5Lexists to answer
  std::size_t k = 1;
  while (true) {
    const auto e = path.find('/', k);
    const std::string sub = path.substr(0, e == std::string::npos ? path.size() : e);
    if (!sub.empty() && sub != "/" && H5Lexists(file_.id(), sub.c_str(), H5P_DEFAULT) <= 0) return false;
    if (e == std::string::npos) return true;
    k = e + 1;
  }
}

void H5File::remove(const std::string& path) {
  Lock lock(h5_mutex());
  if (exists(path) && H5Ldelete(file_.id(), path.c_str(), H5P_DEFAULT) < 0) fail(path_, "cannot remove '" + path + "'");
}

std::vector<std::string> H5File::children(const std::string& group) const {
  Lock lock(h5_mutex());
  std::vector<std::string> out;
  if (!exists(group)) return out;
  H5Handle g(H5Gopen2(file_.id(), group.c_str(), H5P_DEFAULT));
  if (!g.valid()) fail(path_, "'" + group + "' is not a group");
  H5G_info_t info;
  if (H5Gget_info(g.id(), &info) < 0) fail(path_, "cannot list '" + group + "'");
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(g.id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) fail(path_, "cannot list '" + group + "'");
    std::string name(std::size_t(len) + 1, '\0');
    H5Lget_name_by_idx(g.id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(std::size_t(len));
    out.push_back(name);
  }
  return out;
}

void H5File::write_raw(const std::string& path, Archive::Type t, const void* data, std::size_t n,
                       const std::vector<std::uint64_t>& dims_in, int compress) {
  Lock lock(h5_mutex());
  make_groups(parent_of(path));
  std::vector<hsize_t> dims(dims_in.begin(), dims_in.end());
  if (dims.empty()) dims = {hsize_t(n)};
  H5Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr));
  H5Handle plist(H5Pcreate(H5P_DATASET_CREATE));
  if (compress > 0 && n > 0) {
    // chunks of about 64k elements along the last axis, whole rows
    std::vector<hsize_t> chunk = dims;
    hsize_t total = 1;
    for (auto d : chunk) total *= d;
    for (std::size_t k = 0; k + 1 < chunk.size() && total > 65536; ++k) {
      const hsize_t keep = std::max<hsize_t>(1, chunk[k] * 65536 / total);
      total = total / chunk[k] * keep;
      chunk[k] = keep;
    }
    if (chunk.size() == 1) chunk[0] = std::min<hsize_t>(chunk[0], 65536);
    H5Pset_chunk(plist.id(), int(chunk.size()), chunk.data());
    H5Pset_shuffle(plist.id());
    H5Pset_deflate(plist.id(), unsigned(compress));
  }
  if (exists(path)) H5Ldelete(file_.id(), path.c_str(), H5P_DEFAULT);
  H5Handle ds(H5Dcreate2(file_.id(), path.c_str(), mem_type(t), space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT));
  if (!ds.valid()) fail(path_, "cannot create dataset '" + path + "'");
  if (n > 0 && H5Dwrite(ds.id(), mem_type(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(path_, "cannot write dataset '" + path + "' (disk full?)");
}

void H5File::create_series(const std::string& path, const std::string& units) {
  Lock lock(h5_mutex());
  make_groups(parent_of(path));
  const hsize_t dims[1] = {0}, maxdims[1] = {H5S_UNLIMITED}, chunk[1] = {1024};
  H5Handle space(H5Screate_simple(1, dims, maxdims));
  H5Handle plist(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_chunk(plist.id(), 1, chunk);
  H5Handle ds(H5Dcreate2(file_.id(), path.c_str(), H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT));
  if (!ds.valid()) fail(path_, "cannot create dataset '" + path + "'");
  ds.close();
  set_attr(path, "units", units);
}

void H5File::append(const std::string& path, const std::vector<double>& v) {
  Lock lock(h5_mutex());
  if (v.empty()) return;
  H5Handle ds(H5Dopen2(file_.id(), path.c_str(), H5P_DEFAULT));
  if (!ds.valid()) fail(path_, "no dataset '" + path + "'");
  const hsize_t old = length(path);
  const hsize_t now[1] = {old + v.size()}, start[1] = {old}, count[1] = {v.size()};
  if (H5Dset_extent(ds.id(), now) < 0) fail(path_, "cannot extend '" + path + "'");
  H5Handle space(H5Dget_space(ds.id()));
  H5Sselect_hyperslab(space.id(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  H5Handle mem(H5Screate_simple(1, count, nullptr));
  if (H5Dwrite(ds.id(), H5T_NATIVE_DOUBLE, mem.id(), space.id(), H5P_DEFAULT, v.data()) < 0)
    fail(path_, "cannot append to '" + path + "' (disk full?)");
}

void H5File::resize(const std::string& path, std::uint64_t n) {
  Lock lock(h5_mutex());
  H5Handle ds(H5Dopen2(file_.id(), path.c_str(), H5P_DEFAULT));
  if (!ds.valid()) fail(path_, "no dataset '" + path + "'");
  const hsize_t now[1] = {n};
  if (H5Dset_extent(ds.id(), now) < 0) fail(path_, "cannot resize '" + path + "'");
}

std::vector<std::uint64_t> H5File::dims(const std::string& path) const {
  Lock lock(h5_mutex());
  H5Handle ds(H5Dopen2(file_.id(), path.c_str(), H5P_DEFAULT));
  if (!ds.valid()) fail(path_, "no dataset '" + path + "'");
  H5Handle space(H5Dget_space(ds.id()));
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0) fail(path_, "cannot read the shape of '" + path + "'");
  std::vector<hsize_t> d(std::size_t(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space.id(), d.data(), nullptr);
  return std::vector<std::uint64_t>(d.begin(), d.end());
}

std::uint64_t H5File::length(const std::string& path) const {
  std::uint64_t n = 1;
  for (auto d : dims(path)) n *= d;
  return n;
}

namespace {
template <class T>
std::vector<T> read_as(const H5File& f, const std::string& path, hid_t type) {
  Lock lock(h5_mutex());
  std::vector<T> v(f.length(path));
  H5Handle ds(H5Dopen2(f.id(), path.c_str(), H5P_DEFAULT));
  if (!ds.valid()) throw io_error("HDF5 file '" + f.path() + "': no dataset '" + path + "'");
  if (!v.empty() && H5Dread(ds.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw io_error("HDF5 file '" + f.path() + "': cannot read '" + path + "' (damaged?)");
  return v;
}
}  // namespace

std::vector<double> H5File::read_doubles(const std::string& path) const { return read_as<double>(*this, path, H5T_NATIVE_DOUBLE); }
std::vector<float> H5File::read_floats(const std::string& path) const { return read_as<float>(*this, path, H5T_NATIVE_FLOAT); }

void H5File::write_text(const std::string& path, const std::string& text) {
  Lock lock(h5_mutex());
  make_groups(parent_of(path));
  H5Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), std::max<std::size_t>(1, text.size()));
  H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
  H5Handle space(H5Screate(H5S_SCALAR));
  if (exists(path)) H5Ldelete(file_.id(), path.c_str(), H5P_DEFAULT);
  H5Handle ds(H5Dcreate2(file_.id(), path.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid()) fail(path_, "cannot create dataset '" + path + "'");
  const std::string padded = text.empty() ? std::string(1, '\0') : text;
  if (H5Dwrite(ds.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()) < 0)
    fail(path_, "cannot write dataset '" + path + "'");
}

std::string H5File::read_text(const std::string& path) const {
  Lock lock(h5_mutex());
  H5Handle ds(H5Dopen2(file_.id(), path.c_str(), H5P_DEFAULT));
  if (!ds.valid()) fail(path_, "no dataset '" + path + "'");
  H5Handle type(H5Dget_type(ds.id()));
  if (H5Tget_class(type.id()) != H5T_STRING || H5Tis_variable_str(type.id()) > 0)
    fail(path_, "'" + path + "' is not a fixed-length string");
  std::string s(H5Tget_size(type.id()), '\0');
  if (H5Dread(ds.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data()) < 0) fail(path_, "cannot read '" + path + "'");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

void H5File::set_attr(const std::string& object, const std::string& name, const std::string& value) {
  Lock lock(h5_mutex());
  H5Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), std::max<std::size_t>(1, value.size()));
  H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
  H5Handle space(H5Screate(H5S_SCALAR));
  if (H5Aexists_by_name(file_.id(), object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file_.id(), object.c_str(), name.c_str(), H5P_DEFAULT);
  H5Handle a(H5Acreate_by_name(file_.id(), object.c_str(), name.c_str(), type.id(), space.id(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT));
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (!a.valid() || H5Awrite(a.id(), type.id(), padded.data()) < 0)
    fail(path_, "cannot write attribute '" + name + "' of '" + object + "'");
}

void H5File::set_attr(const std::string& object, const std::string& name, double value) {
  Lock lock(h5_mutex());
  H5Handle space(H5Screate(H5S_SCALAR));
  if (H5Aexists_by_name(file_.id(), object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file_.id(), object.c_str(), name.c_str(), H5P_DEFAULT);
  H5Handle a(H5Acreate_by_name(file_.id(), object.c_str(), name.c_str(), H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.id(), H5T_NATIVE_DOUBLE, &value) < 0)
    fail(path_, "cannot write attribute '" + name + "' of '" + object + "'");
}

bool H5File::has_attr(const std::string& object, const std::string& name) const {
  Lock lock(h5_mutex());
  return exists(object) && H5Aexists_by_name(file_.id(), object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::string H5File::attr_text(const std::string& object, const std::string& name) const {
  Lock lock(h5_mutex());
  H5Handle a(H5Aopen_by_name(file_.id(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid()) fail(path_, "no attribute '" + name + "' on '" + object + "'");
  H5Handle type(H5Aget_type(a.id()));
  if (H5Tget_class(type.id()) != H5T_STRING || H5Tis_variable_str(type.id()) > 0)
    fail(path_, "attribute '" + name + "' of '" + object + "' is not a fixed-length string");
  std::string s(H5Tget_size(type.id()), '\0');
  if (H5Aread(a.id(), type.id(), s.data()) < 0) fail(path_, "cannot read attribute '" + name + "'");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

double H5File::attr_double(const std::string& object, const std::string& name) const {
  Lock lock(h5_mutex());
  H5Handle a(H5Aopen_by_name(file_.id(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
  double v = 0;
  if (!a.valid() || H5Aread(a.id(), H5T_NATIVE_DOUBLE, &v) < 0)
    fail(path_, "no numeric attribute '" + name + "' on '" + object + "'");
  return v;
}

void write_archive(const std::string& path, const Archive& a, const std::vector<std::pair<std::string, std::string>>& attrs) {
  const std::string tmp = path + ".tmp";
  {
    Lock lock(h5_mutex());
    H5File f = H5File::create(tmp);
    try {
      for (const auto& [name, e] : a.entries()) f.write_raw("/" + name, e.type, e.data(), e.count, {}, 0);
      for (const auto& [k, v] : attrs) f.set_attr("/", k, v);
      f.flush();
      f.close();
    } catch (...) {
      std::remove(tmp.c_str());
      throw;
    }
  }
  // the data on disk before the name points at it
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!synced || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw io_error("cannot write '" + path + "': " + std::strerror(e));
  }
}

Archive read_archive(const std::string& path) {
  Lock lock(h5_mutex());
  H5File f = H5File::open(path, false);
  Archive a;
  struct Visit {
    H5File* f;
    Archive* a;
    std::string error;
  } visit{&f, &a, {}};
  const auto cb = [](hid_t, const char* name, const H5O_info_t* info, void* op) -> herr_t {
    auto& v = *static_cast<Visit*>(op);
    if (info->type != H5O_TYPE_DATASET) return 0;
    H5Handle ds(H5Dopen2(v.f->id(), name, H5P_DEFAULT));
    if (!ds.valid()) return -1;
    H5Handle type(H5Dget_type(ds.id()));
    const H5T_class_t cls = H5Tget_class(type.id());
    const std::size_t size = H5Tget_size(type.id());
    Archive::Type t;
    if (cls == H5T_FLOAT) t = size == 8 ? Archive::Type::f64 : Archive::Type::f32;
    else if (cls == H5T_INTEGER) t = size == 8 ? Archive::Type::i64 : size == 4 ? Archive::Type::i32 : Archive::Type::u8;
    else return 0;  // strings and others are not archive entries
    H5Handle space(H5Dget_space(ds.id()));
    const hssize_t n = H5Sget_simple_extent_npoints(space.id());
    if (n < 0) return -1;
    std::vector<unsigned char> bytes(std::size_t(n) * Archive::size_of(t));
    if (n > 0 && H5Dread(ds.id(), mem_type(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0) {
      v.error = std::string("cannot read '") + name + "' (damaged?)";
      return -1;
    }
    v.a->put_raw(name, t, std::size_t(n), std::move(bytes));
    return 0;
  };
  if (H5Ovisit2(f.id(), H5_INDEX_NAME, H5_ITER_INC, cb, &visit, H5O_INFO_BASIC) < 0)
    fail(path, visit.error.empty() ? "cannot read it (damaged or truncated?)" : visit.error);
  return a;
}

}  // namespace runout::io
