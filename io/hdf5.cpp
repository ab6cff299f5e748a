// HDF5 results through the C API. Layout (all names relative to the root group):
//   attributes  config_toml, version, seed (u64), and whatever set_attribute adds
//   <series>/   one extendible, chunked 1-D float64 dataset per column; attribute "columns"
//   snapshots/<index>/  attribute time_s, datasets xyz (n x 3) and one per field
//   <name>      arrays from write_array
// Files use the HDF5 1.8 format (readable by every current tool) so that attributes larger than
// 64 KiB (a long config) go to dense storage and groups can keep their creation order.
#include "io/hdf5.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <set>
#include <string_view>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/version.hpp"

namespace auger::io {
namespace fs = std::filesystem;

namespace {

constexpr hsize_t kSeriesChunkRows = 1024;      // 8 KiB per column chunk; rows are buffered to this
constexpr hsize_t kArrayChunkValues = 1 << 17;  // 1 MiB of doubles per chunk of a large array
constexpr unsigned kDeflateLevel = 1;           // level 4: 3 % smaller, 50 % more CPU (bench_io)
constexpr std::string_view kColumnsAttribute = "columns";
constexpr std::string_view kSnapshotsGroup = "snapshots";

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = other.id_;
      closer_ = other.closer_;
      other.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Close now; returns false when HDF5 reports a failure (e.g. the final write of a file).
  bool reset() {
    bool ok = true;
    if (id_ >= 0 && closer_) ok = closer_(id_) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

/// HDF5 prints its error stack to stderr by default; we turn each failure into one exception line.
void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

/// The innermost message of HDF5's error stack (the most specific cause).
std::string hdf5_error() {
  std::string text;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        if (n == 0 && e && e->desc) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? "HDF5 error" : text;
}

Handle checked(hid_t id, Handle::Closer closer, const fs::path& file, std::string_view what) {
  if (id < 0) throw RunError(fmt::format("{}: cannot {}: {}", file.string(), what, hdf5_error()));
  return Handle(id, closer);
}

void check(herr_t status, const fs::path& file, std::string_view what) {
  if (status < 0)
    throw RunError(fmt::format("{}: cannot {}: {}", file.string(), what, hdf5_error()));
}

/// "a/b/c" → {"a","b","c"}; refuses empty names and empty or "." components.
std::vector<std::string> name_parts(const fs::path& file, const std::string& name,
                                    std::string_view what) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= name.size()) {
    const auto slash = name.find('/', start);
    const auto end = slash == std::string::npos ? name.size() : slash;
    parts.push_back(name.substr(start, end - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  for (const auto& p : parts) {
    if (p.empty() || p == "." || p == "..") {
      throw RunError(fmt::format("{}: {} name '{}': expected names like 'a' or 'a/b'",
                                 file.string(), what, name));
    }
  }
  return parts;
}

/// Whether every component of `name` exists below `loc` (H5Lexists needs each parent to exist).
bool link_exists(hid_t loc, const std::string& name) {
  std::string prefix;
  std::size_t start = 0;
  while (true) {
    const auto slash = name.find('/', start);
    prefix = name.substr(0, slash);
    if (prefix.empty() || H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

/// Group creation keeping link order, so fields and columns list in the order they were written.
Handle ordered_group_plist(const fs::path& file) {
  Handle gcpl = checked(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, file, "create a property list");
  check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), file,
        "set the link order");
  return gcpl;
}

/// Open the group at `parts` below `loc`, creating missing levels.
Handle open_or_create_group(hid_t loc, const std::vector<std::string>& parts,
                            const fs::path& file) {
  Handle current = checked(H5Gopen2(loc, "/", H5P_DEFAULT), H5Gclose, file, "open the root group");
  for (const auto& p : parts) {
    const htri_t exists = H5Lexists(current.get(), p.c_str(), H5P_DEFAULT);
    Handle next;
    if (exists > 0) {
      next = checked(H5Gopen2(current.get(), p.c_str(), H5P_DEFAULT), H5Gclose, file,
                     fmt::format("open group '{}' (is it a dataset?)", p));
    } else {
      Handle gcpl = ordered_group_plist(file);
      next = checked(H5Gcreate2(current.get(), p.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                     H5Gclose, file, fmt::format("create group '{}'", p));
    }
    current = std::move(next);
  }
  return current;
}

/// The group holding `name`'s last component, and that component.
std::pair<Handle, std::string> parent_of(hid_t file_id, const std::string& name,
                                         const fs::path& file, std::string_view what) {
  std::vector<std::string> parts = name_parts(file, name, what);
  std::string leaf = parts.back();
  parts.pop_back();
  return {open_or_create_group(file_id, parts, file), leaf};
}

void remove_if_present(hid_t loc, const std::string& leaf, const fs::path& file) {
  if (H5Lexists(loc, leaf.c_str(), H5P_DEFAULT) > 0) {
    check(H5Ldelete(loc, leaf.c_str(), H5P_DEFAULT), file, fmt::format("replace '{}'", leaf));
  }
}

/// A float64 dataset of shape `dims` holding `data` (row-major); chunked and compressed when
/// it is not empty.
void write_dataset(hid_t loc, const std::string& leaf, const double* data,
                   const std::vector<hsize_t>& dims, const fs::path& file) {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  Handle space = checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                         H5Sclose, file, "create a dataspace");
  Handle dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, file, "create a property list");
  if (total > 0) {
    const hsize_t row_values = total / dims[0];
    std::vector<hsize_t> chunk = dims;
    chunk[0] =
        std::clamp<hsize_t>(kArrayChunkValues / std::max<hsize_t>(row_values, 1), 1, dims[0]);
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), file,
          "set the chunk size");
    if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
      // Byte shuffle first: it groups the exponents of neighbouring doubles so zlib finds them.
      check(H5Pset_shuffle(dcpl.get()), file, "set the shuffle filter");
      check(H5Pset_deflate(dcpl.get(), kDeflateLevel), file, "set compression");
    }
  }
  Handle ds = checked(H5Dcreate2(loc, leaf.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT),
                      H5Dclose, file, fmt::format("create dataset '{}'", leaf));
  if (total > 0) {
    check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file,
          fmt::format("write dataset '{}'", leaf));
  }
}

void write_string_attribute(hid_t loc, const std::string& name, const std::string& value,
                            const fs::path& file) {
  if (H5Aexists(loc, name.c_str()) > 0)
    check(H5Adelete(loc, name.c_str()), file, "replace an attribute");
  Handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, file, "create a string type");
  check(H5Tset_size(type.get(), value.size() + 1), file, "size a string type");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), file, "set string padding");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "set the character set");
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, file, "create a dataspace");
  Handle attr =
      checked(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose, file, fmt::format("create attribute '{}'", name));
  check(H5Awrite(attr.get(), type.get(), value.c_str()), file,
        fmt::format("write attribute '{}'", name));
}

template <typename T>
void write_scalar_attribute(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                            T value, const fs::path& file) {
  if (H5Aexists(loc, name.c_str()) > 0)
    check(H5Adelete(loc, name.c_str()), file, "replace an attribute");
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, file, "create a dataspace");
  Handle attr =
      checked(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose, file, fmt::format("create attribute '{}'", name));
  check(H5Awrite(attr.get(), mem_type, &value), file, fmt::format("write attribute '{}'", name));
}

std::string joined(const std::vector<std::string>& names, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? std::string(sep) : "") + names[i];
  return out;
}

/// File access: the 1.8 format; where the file system has no locks (some NFS mounts), go on
/// without them instead of failing (HDF5 >= 1.10.7).
Handle file_access_plist(const fs::path& file) {
  Handle fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, file, "create a property list");
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), file,
        "set the file format");
#if H5_VERSION_GE(1, 10, 7)
  check(H5Pset_file_locking(fapl.get(), true, true), file, "set file locking");
#endif
  return fapl;
}

// ------------------------------------------------------------------ reading

/// Read errors are about the input the user pointed us at: InputError.
[[noreturn]] void input_error(const fs::path& file, const std::string& what) {
  throw InputError(fmt::format("{}: {}", file.string(), what));
}

Handle open_for_reading(const fs::path& file) {
  silence_hdf5();
  if (!fs::is_regular_file(file))
    input_error(file, "cannot read the file: expected an HDF5 results file");
  if (H5Fis_hdf5(file.c_str()) <= 0)
    input_error(file, "not an HDF5 file: expected an HDF5 results file");
  const hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDONLY, file_access_plist(file).get());
  if (id < 0) input_error(file, fmt::format("cannot open as HDF5: {}", hdf5_error()));
  return Handle(id, H5Fclose);
}

std::vector<double> read_dataset(hid_t file_id, const fs::path& file, const std::string& name,
                                 std::vector<hsize_t>* dims_out = nullptr) {
  if (!link_exists(file_id, name)) input_error(file, fmt::format("no dataset '{}'", name));
  // H5Oopen + H5Iget_type rather than H5Oget_info, whose signature changed in HDF5 1.12.
  const hid_t object_id = H5Oopen(file_id, name.c_str(), H5P_DEFAULT);
  if (object_id < 0) input_error(file, fmt::format("cannot open '{}': {}", name, hdf5_error()));
  Handle ds(object_id, H5Oclose);
  if (H5Iget_type(object_id) != H5I_DATASET)
    input_error(file, fmt::format("'{}' is not a dataset", name));
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    input_error(file, fmt::format("dataset '{}' is not numeric", name));
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<double> values(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (!values.empty() &&
      H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    input_error(file, fmt::format("cannot read dataset '{}': {}", name, hdf5_error()));
  }
  if (dims_out) *dims_out = dims;
  return values;
}

Handle open_attribute(hid_t file_id, const fs::path& file, const std::string& name,
                      const std::string& object = "/") {
  if (H5Aexists_by_name(file_id, object.c_str(), name.c_str(), H5P_DEFAULT) <= 0) {
    input_error(file, object == "/" ? fmt::format("no attribute '{}'", name)
                                    : fmt::format("no attribute '{}' on '{}'", name, object));
  }
  const hid_t id = H5Aopen_by_name(file_id, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) input_error(file, fmt::format("cannot open attribute '{}': {}", name, hdf5_error()));
  return Handle(id, H5Aclose);
}

std::string read_string_attribute_at(hid_t file_id, const fs::path& file, const std::string& name,
                                     const std::string& object = "/") {
  Handle attr = open_attribute(file_id, file, name, object);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    input_error(file, fmt::format("attribute '{}' is not a string", name));
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_cset(mem.get(),
              H5Tget_cset(type.get()));  // HDF5 converts no character sets: match the file's
  if (H5Tis_variable_str(type.get()) > 0) {
    // Variable-length strings (h5py's default): HDF5 allocates, we free.
    H5Tset_size(mem.get(), H5T_VARIABLE);
    char* text = nullptr;
    if (H5Aread(attr.get(), mem.get(), &text) < 0) {
      input_error(file, fmt::format("cannot read attribute '{}': {}", name, hdf5_error()));
    }
    std::string value = text ? text : "";
    H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string buffer(size + 1, '\0');
  H5Tset_size(mem.get(), size + 1);
  H5Tset_strpad(mem.get(), H5T_STR_NULLTERM);
  if (H5Aread(attr.get(), mem.get(), buffer.data()) < 0) {
    input_error(file, fmt::format("cannot read attribute '{}': {}", name, hdf5_error()));
  }
  buffer.resize(buffer.find('\0'));
  if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD) {
    buffer.erase(buffer.find_last_not_of(' ') + 1);
  }
  return buffer;
}

template <typename T>
T read_scalar_attribute(hid_t file_id, const fs::path& file, const std::string& name,
                        hid_t mem_type, const std::string& object = "/") {
  Handle attr = open_attribute(file_id, file, name, object);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    input_error(file, fmt::format("attribute '{}' is not numeric", name));
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    input_error(file, fmt::format("attribute '{}' is not a single value", name));
  }
  T value{};
  if (H5Aread(attr.get(), mem_type, &value) < 0) {
    input_error(file, fmt::format("cannot read attribute '{}': {}", name, hdf5_error()));
  }
  return value;
}

/// Names of the links in `group`, by creation order when tracked, else by name.
std::vector<std::string> link_names(hid_t group, const fs::path& file) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0)
    input_error(file, fmt::format("cannot list a group: {}", hdf5_error()));
  Handle gcpl(H5Gget_create_plist(group), H5Pclose);
  unsigned order_flags = 0;
  H5Pget_link_creation_order(gcpl.get(), &order_flags);
  const H5_index_t by = (order_flags & H5P_CRT_ORDER_INDEXED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size =
        H5Lget_name_by_idx(group, ".", by, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) input_error(file, fmt::format("cannot list a group: {}", hdf5_error()));
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    H5Lget_name_by_idx(group, ".", by, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(size));
    names.push_back(std::move(name));
  }
  return names;
}

void sync_to_disk(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

// ------------------------------------------------------------------ H5Results

struct H5Results::Impl {
  struct Series {
    std::vector<std::string> columns;
    std::vector<Handle> datasets;  // one per column
    std::vector<double> pending;   // buffered rows, row-major
    hsize_t rows_written = 0;
  };

  fs::path final_path, part_path;
  Handle file;
  std::map<std::string, Series> series;
  bool closed = false;

  hid_t id() const {
    silence_hdf5();  // per thread in thread-safe HDF5 builds: a worker thread may call us
    if (closed) throw RunError(fmt::format("{}: results file already closed", final_path.string()));
    return file.get();
  }

  void write_pending(Series& s) {
    const hsize_t ncol = s.columns.size();
    const hsize_t rows = s.pending.size() / ncol;
    if (rows == 0) return;
    std::vector<double> column(rows);
    for (hsize_t c = 0; c < ncol; ++c) {
      for (hsize_t r = 0; r < rows; ++r) column[r] = s.pending[r * ncol + c];
      const hid_t ds = s.datasets[c].get();
      const hsize_t new_size = s.rows_written + rows;
      check(H5Dset_extent(ds, &new_size), final_path, "extend a series");
      Handle space = checked(H5Dget_space(ds), H5Sclose, final_path, "get a dataspace");
      const hsize_t start = s.rows_written;
      check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, &start, nullptr, &rows, nullptr),
            final_path, "select series rows");
      Handle memory =
          checked(H5Screate_simple(1, &rows, nullptr), H5Sclose, final_path, "create a dataspace");
      check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, column.data()),
            final_path, fmt::format("append to series column '{}'", s.columns[c]));
    }
    s.rows_written += rows;
    s.pending.clear();
  }

  void write_all_pending() {
    for (auto& [name, s] : series) write_pending(s);
  }

  /// Close every HDF5 object; returns false when closing the file failed (data not on disk).
  bool close_handles() {
    series.clear();
    return file.reset();
  }
};

H5Results::H5Results(fs::path path, const std::string& config_toml, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  silence_hdf5();
  impl_->final_path = std::move(path);
  impl_->part_path = impl_->final_path;
  impl_->part_path += ".part";
  if (impl_->final_path.has_parent_path()) ensure_directory(impl_->final_path.parent_path());
  const fs::path& p = impl_->final_path;
  Handle fapl = file_access_plist(p);
  Handle fcpl = checked(H5Pcreate(H5P_FILE_CREATE), H5Pclose, p, "create a property list");
  check(H5Pset_link_creation_order(fcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), p,
        "set the link order");
  impl_->file =
      checked(H5Fcreate(impl_->part_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose,
              p, fmt::format("create the results file '{}'", impl_->part_path.string()));
  set_attribute("config_toml", config_toml);
  set_attribute("version", std::string(auger::version()));
  write_scalar_attribute(impl_->file.get(), "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, seed, p);
}

H5Results::~H5Results() {
  if (!impl_ || impl_->closed) return;
  try {
    impl_->write_all_pending();  // keep everything in the .part file for diagnosis
  } catch (...) {
    // The run is already failing; the partial file is a courtesy.
  }
  impl_->close_handles();
}

const fs::path& H5Results::path() const { return impl_->final_path; }

void H5Results::define_series(const std::string& group, const std::vector<std::string>& columns) {
  const hid_t file = impl_->id();
  const fs::path& p = impl_->final_path;
  if (impl_->series.count(group)) {
    throw RunError(fmt::format("{}: series '{}' is defined twice", p.string(), group));
  }
  if (columns.empty())
    throw RunError(fmt::format("{}: series '{}' has no columns", p.string(), group));
  std::set<std::string> seen;
  for (const auto& c : columns) {
    if (c.empty() || c.find_first_of("/,") != std::string::npos || !seen.insert(c).second) {
      throw RunError(
          fmt::format("{}: series '{}' column '{}': expected unique names without '/' or ','",
                      p.string(), group, c));
    }
  }
  Handle g = open_or_create_group(file, name_parts(p, group, "series"), p);
  write_string_attribute(g.get(), std::string(kColumnsAttribute), joined(columns, ","), p);
  Impl::Series s;
  s.columns = columns;
  const hsize_t initial = 0, unlimited = H5S_UNLIMITED;
  for (const auto& c : columns) {
    Handle space =
        checked(H5Screate_simple(1, &initial, &unlimited), H5Sclose, p, "create a dataspace");
    Handle dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, p, "create a property list");
    check(H5Pset_chunk(dcpl.get(), 1, &kSeriesChunkRows), p, "set the chunk size");
    s.datasets.push_back(checked(H5Dcreate2(g.get(), c.c_str(), H5T_IEEE_F64LE, space.get(),
                                            H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                                 H5Dclose, p,
                                 fmt::format("create series column '{}/{}'", group, c)));
  }
  s.pending.reserve(kSeriesChunkRows * columns.size());
  impl_->series.emplace(group, std::move(s));
}

void H5Results::append_row(const std::string& group, const std::vector<double>& row) {
  impl_->id();
  auto it = impl_->series.find(group);
  if (it == impl_->series.end()) {
    throw RunError(
        fmt::format("{}: series '{}' was not defined", impl_->final_path.string(), group));
  }
  Impl::Series& s = it->second;
  if (row.size() != s.columns.size()) {
    throw RunError(fmt::format("{}: series '{}' row has {} values, expected {} ({})",
                               impl_->final_path.string(), group, row.size(), s.columns.size(),
                               joined(s.columns, ", ")));
  }
  s.pending.insert(s.pending.end(), row.begin(), row.end());
  // Rows go to the file a chunk at a time: one extend per chunk, not per step.
  if (s.pending.size() >= kSeriesChunkRows * s.columns.size()) impl_->write_pending(s);
}

void H5Results::write_snapshot(int index, double time_s, const PointCloud& points) {
  const hid_t file = impl_->id();
  const fs::path& p = impl_->final_path;
  if (index < 0)
    throw RunError(fmt::format("{}: snapshot index {}: expected 0 or more", p.string(), index));
  if (points.xyz.size() % 3 != 0) {
    throw RunError(fmt::format("{}: snapshot {}: {} coordinates is not a multiple of 3", p.string(),
                               index, points.xyz.size()));
  }
  const hsize_t n = points.xyz.size() / 3;
  std::set<std::string> seen{"xyz"};
  for (const Field& f : points.fields) {
    if (f.name.empty() || f.name.find('/') != std::string::npos || !seen.insert(f.name).second) {
      throw RunError(
          fmt::format("{}: snapshot {} field '{}': expected a unique name without '/', not 'xyz'",
                      p.string(), index, f.name));
    }
    if (f.components < 1 || f.values.size() != n * static_cast<hsize_t>(f.components)) {
      throw RunError(fmt::format(
          "{}: snapshot {} field '{}' has {} values, expected {} components x {} points",
          p.string(), index, f.name, f.values.size(), f.components, n));
    }
  }
  Handle snapshots = open_or_create_group(file, {std::string(kSnapshotsGroup)}, p);
  const std::string leaf = std::to_string(index);
  remove_if_present(snapshots.get(), leaf, p);
  Handle gcpl = ordered_group_plist(p);
  Handle g =
      checked(H5Gcreate2(snapshots.get(), leaf.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
              H5Gclose, p, fmt::format("create snapshot {}", index));
  write_scalar_attribute(g.get(), "time_s", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, time_s, p);
  write_dataset(g.get(), "xyz", points.xyz.data(), {n, 3}, p);
  for (const Field& f : points.fields) {
    std::vector<hsize_t> dims{n};
    if (f.components > 1) dims.push_back(static_cast<hsize_t>(f.components));
    write_dataset(g.get(), f.name, f.values.data(), dims, p);
  }
}

void H5Results::write_array(const std::string& name, const std::vector<double>& values,
                            int components) {
  const hid_t file = impl_->id();
  const fs::path& p = impl_->final_path;
  if (components < 1 || values.size() % static_cast<std::size_t>(components) != 0) {
    throw RunError(fmt::format("{}: array '{}' has {} values: expected a multiple of {} components",
                               p.string(), name, values.size(), components));
  }
  if (impl_->series.count(name)) {
    throw RunError(fmt::format("{}: array '{}' would replace a series", p.string(), name));
  }
  auto [parent, leaf] = parent_of(file, name, p, "array");
  remove_if_present(parent.get(), leaf, p);
  std::vector<hsize_t> dims{values.size() / static_cast<std::size_t>(components)};
  if (components > 1) dims.push_back(static_cast<hsize_t>(components));
  write_dataset(parent.get(), leaf, values.data(), dims, p);
}

void H5Results::set_attribute(const std::string& name, const std::string& value) {
  if (name.empty())
    throw RunError(fmt::format("{}: an attribute has no name", impl_->final_path.string()));
  write_string_attribute(impl_->id(), name, value, impl_->final_path);
}

void H5Results::set_attribute(const std::string& name, double value) {
  if (name.empty())
    throw RunError(fmt::format("{}: an attribute has no name", impl_->final_path.string()));
  write_scalar_attribute(impl_->id(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, value,
                         impl_->final_path);
}

void H5Results::flush() {
  const hid_t file = impl_->id();
  impl_->write_all_pending();
  check(H5Fflush(file, H5F_SCOPE_GLOBAL), impl_->final_path, "flush the results file");
}

void H5Results::close() {
  if (impl_->closed) return;
  impl_->write_all_pending();
  impl_->closed = true;
  if (!impl_->close_handles()) {
    throw RunError(fmt::format("{}: cannot finish the results file: {}", impl_->final_path.string(),
                               hdf5_error()));
  }
  sync_to_disk(impl_->part_path);
  std::error_code ec;
  fs::rename(impl_->part_path, impl_->final_path, ec);
  if (ec) {
    throw RunError(fmt::format("{}: cannot move the results file into place: {}",
                               impl_->final_path.string(), ec.message()));
  }
}

// ------------------------------------------------------------------ readers

std::vector<double> read_series_column(const fs::path& path, const std::string& group,
                                       const std::string& column) {
  Handle file = open_for_reading(path);
  const std::string name = group + "/" + column;
  if (!link_exists(file.get(), name)) {
    if (link_exists(file.get(), group) &&
        H5Aexists_by_name(file.get(), group.c_str(), kColumnsAttribute.data(), H5P_DEFAULT) > 0) {
      input_error(path, fmt::format("no series column '{}' (columns: {})", name,
                                    read_string_attribute_at(
                                        file.get(), path, std::string(kColumnsAttribute), group)));
    }
    input_error(path, fmt::format("no series column '{}'", name));
  }
  return read_dataset(file.get(), path, name);
}

std::vector<std::string> read_series_columns(const fs::path& path, const std::string& group) {
  Handle file = open_for_reading(path);
  if (!link_exists(file.get(), group)) input_error(path, fmt::format("no series '{}'", group));
  const std::string text =
      read_string_attribute_at(file.get(), path, std::string(kColumnsAttribute), group);
  std::vector<std::string> columns;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    columns.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return columns;
}

std::string read_string_attribute(const fs::path& path, const std::string& name) {
  Handle file = open_for_reading(path);
  return read_string_attribute_at(file.get(), path, name);
}

double read_double_attribute(const fs::path& path, const std::string& name) {
  Handle file = open_for_reading(path);
  return read_scalar_attribute<double>(file.get(), path, name, H5T_NATIVE_DOUBLE);
}

std::uint64_t read_seed(const fs::path& path) {
  Handle file = open_for_reading(path);
  return read_scalar_attribute<std::uint64_t>(file.get(), path, "seed", H5T_NATIVE_UINT64);
}

std::vector<double> read_array(const fs::path& path, const std::string& name) {
  Handle file = open_for_reading(path);
  return read_dataset(file.get(), path, name);
}

bool has_dataset(const fs::path& path, const std::string& name) {
  Handle file = open_for_reading(path);
  return link_exists(file.get(), name);
}

std::vector<int> read_snapshot_indices(const fs::path& path) {
  Handle file = open_for_reading(path);
  std::vector<int> indices;
  if (!link_exists(file.get(), std::string(kSnapshotsGroup))) return indices;
  Handle g(H5Gopen2(file.get(), kSnapshotsGroup.data(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) input_error(path, "'snapshots' is not a group");
  for (const auto& n : link_names(g.get(), path)) {
    if (!n.empty() && n.find_first_not_of("0123456789") == std::string::npos)
      indices.push_back(std::stoi(n));
  }
  std::sort(indices.begin(), indices.end());
  return indices;
}

Snapshot read_snapshot(const fs::path& path, int index) {
  Handle file = open_for_reading(path);
  const std::string group = fmt::format("{}/{}", kSnapshotsGroup, index);
  if (!link_exists(file.get(), group)) input_error(path, fmt::format("no snapshot '{}'", group));
  Snapshot snap;
  snap.index = index;
  snap.time_s = read_scalar_attribute<double>(file.get(), path, "time_s", H5T_NATIVE_DOUBLE, group);
  snap.points.xyz = read_dataset(file.get(), path, group + "/xyz");
  Handle g(H5Gopen2(file.get(), group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) input_error(path, fmt::format("'{}' is not a group", group));
  const std::vector<std::string> names = link_names(g.get(), path);  // fields in the order written
  const std::size_t n = snap.points.xyz.size() / 3;
  for (const auto& name : names) {
    if (name == "xyz") continue;
    Field f;
    f.name = name;
    std::vector<hsize_t> dims;
    f.values = read_dataset(file.get(), path, group + "/" + name, &dims);
    f.components = dims.size() > 1 ? static_cast<int>(dims[1]) : 1;
    if (dims.empty() || dims[0] != n) {
      input_error(path, fmt::format("snapshot field '{}/{}' has {} rows, expected {} points", group,
                                    name, dims.empty() ? 0 : dims[0], n));
    }
    snap.points.fields.push_back(std::move(f));
  }
  return snap;
}

}  // namespace auger::io
