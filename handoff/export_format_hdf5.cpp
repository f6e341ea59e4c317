// The hdf5 export format (handoff/export_formats.hpp): the datasets and attributes, and their checks
// when read back. libhdf5 itself is in the HDF5 module, called through its table
// (handoff/hdf5_module_detail.hpp, docs/architecture.md "The HDF5 module").
#include "handoff/export_format_detail.hpp"

#include "handoff/export_metadata.hpp"
#include "handoff/hdf5_module_detail.hpp"
#include "problems/errors.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <vector>

namespace symdock::export_detail {

namespace {

/// An open file of the module, closed at the end of its scope.
struct H5File {
  H5File(const symdock_hdf5_api& a, std::int64_t file) : api(a), id(file) {}
  const symdock_hdf5_api& api;
  std::int64_t id;
  ~H5File() {
    if (id >= 0) api.close(id);
  }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
};

/// The module's table; `Failure` (OutputError for export, CorruptError for verify,
/// docs/exit-codes.md) when it cannot be loaded.
template <class Failure>
const symdock_hdf5_api& api(const std::string& what) {
  const Hdf5Module& m = hdf5Module();
  if (m.api == nullptr) throw Failure(fmt::format("{}: {}", what, m.error));
  return *m.api;
}

void h5check(int status, const char* what) {
  if (status < 0) throw InternalError(fmt::format("internal error: HDF5: {} failed", what));
}

}  // namespace

std::string renderHdf5(const Json& meta, const SampleTable& tab) {
  const symdock_hdf5_api& h5 = api<OutputError>("hdf5 export");
  H5File file{h5, h5.create()};
  h5check(file.id < 0 ? -1 : 0, "H5Fcreate (in memory)");
  const std::int64_t f = file.id;
  const auto rows = static_cast<std::uint64_t>(tab.rows());
  auto dataset = [&](const char* name, int c0, int ncols, const std::string& unit, const std::string& cols) {
    std::vector<double> v;
    for (int r = 0; r < tab.rows(); ++r) {
      for (int c = c0; c < c0 + ncols; ++c) v.push_back(tab.at(r, c));
    }
    const std::uint64_t dims[2] = {rows, static_cast<std::uint64_t>(ncols)};
    h5check(h5.make_dataset(f, name, ncols == 1 ? 1 : 2, dims, v.data()), name);
    h5check(h5.set_string(f, name, "units", unit.c_str()), "units attribute");
    h5check(h5.set_string(f, name, "columns", cols.c_str()), "columns attribute");
  };
  std::string all_cols, all_units;
  for (const Column& c : tab.columns) {
    all_cols += (all_cols.empty() ? "" : ",") + c.name;
    all_units += (all_units.empty() ? "" : ",") + c.unit;
  }
  auto names = [&](int c0, int n) {
    std::string s;
    for (int c = c0; c < c0 + n; ++c) s += (s.empty() ? "" : ",") + tab.columns[c].name;
    return s;
  };
  const int J = tab.joints;
  dataset("samples", 0, tab.cols(), all_units, all_cols);
  dataset("time", 0, 1, "s", "t");
  dataset("positions", tab.colTheta(0), J, "rad", names(tab.colTheta(0), J));
  dataset("velocities", tab.colRate(0), J, "rad/s", names(tab.colRate(0), J));
  dataset("accelerations", tab.colAccel(0), J, "rad/s^2", names(tab.colAccel(0), J));
  dataset("efforts", tab.colTorque(0), J, "N m", names(tab.colTorque(0), J));
  dataset("end_a", tab.colEndA(), 2, "m", "end_a_x,end_a_y");
  dataset("base_attitude", tab.colBase(), 1, "rad", "base_attitude");
  dataset("base_rate", tab.colBase() + 1, 1, "rad/s", "base_rate");
  h5check(h5.set_string(f, "/", "schema", kExportSchema), "schema attribute");
  h5check(h5.set_int(f, "/", "schema_version", kExportVersion), "schema_version attribute");
  h5check(h5.set_uint(f, "/", "crc32", tab.crc()), "crc32 attribute");
  h5check(h5.set_double(f, "/", "sample_period", meta["sample_period"].get<double>()), "sample_period attribute");
  h5check(h5.set_double(f, "/", "duration", meta["duration"].get<double>()), "duration attribute");
  h5check(h5.set_int(f, "/", "sample_count", tab.rows()), "sample_count attribute");
  h5check(h5.set_int(f, "/", "joint_count", J), "joint_count attribute");
  // The most used metadata fields as plain attributes too (h5dump -A shows them); "metadata" has all.
  const std::pair<const char*, std::string> strings[] = {
      {"problem", meta["problem"]["name"].get<std::string>()},   {"problem_sha256", meta["problem"]["sha256"].get<std::string>()},
      {"objective", meta["objective"].get<std::string>()},       {"planner", meta["planner"].get<std::string>()},
      {"created", meta["created"].get<std::string>()},           {"epoch", meta["epoch"].get<std::string>()},
      {"symdock_version", meta["symdock_version"].get<std::string>()}};
  for (const auto& [key, value] : strings) h5check(h5.set_string(f, "/", key, value.c_str()), key);
  h5check(h5.set_double(f, "/", "time_scale", meta["time_scale"].get<double>()), "time_scale attribute");
  h5check(h5.set_string(f, "/", "metadata", meta.dump().c_str()), "metadata attribute");
  const std::int64_t size = h5.image(f, nullptr, 0);
  if (size <= 0) throw InternalError("internal error: HDF5: H5Fget_file_image failed");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (h5.image(f, bytes.data(), bytes.size()) != size) throw InternalError("internal error: HDF5: H5Fget_file_image failed");
  return bytes;
}

ExportFile readHdf5(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "hdf5";
  const symdock_hdf5_api& h5 = api<CorruptError>(path + ": hdf5");
  H5File file{h5, h5.open_image(bytes.data(), bytes.size())};  // the module copies the image
  if (file.id < 0) corrupt(path, "HDF5: the file image cannot be opened");
  const std::int64_t h = file.id;
  std::uint64_t dims[2] = {0, 0}, elements = 0;
  std::size_t tsize = 0;
  int rank = 0, is_float = 0;
  if (h5.string_size(h, "/", "metadata", &tsize) < 0) corrupt(path, "HDF5: no metadata attribute");
  std::string meta(tsize + 1, '\0');
  if (h5.get_string(h, "/", "metadata", meta.data()) < 0) corrupt(path, "HDF5: metadata attribute unreadable");
  meta.resize(std::strlen(meta.c_str()));
  f.meta = parseMetaJson(path, meta);
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  unsigned int crc = 0;
  if (h5.get_uint(h, "/", "crc32", &crc) < 0) corrupt(path, "HDF5: no crc32 attribute");
  if (crcHex(crc) != metaString(f.meta, "crc32")) {
    corrupt(path, fmt::format("HDF5: crc32 attribute {} != metadata crc32 {}", crcHex(crc), metaString(f.meta, "crc32")));
  }
  if (h5.dataset_info(h, "samples", &rank, dims, &elements, &is_float) < 0 || rank != 2 || !is_float) {
    corrupt(path, "HDF5: no 2-D float dataset \"samples\"");
  }
  if (static_cast<int>(dims[1]) != f.table.cols()) corrupt(path, fmt::format("HDF5: samples has {} columns, expected {}", dims[1], f.table.cols()));
  f.table.data.resize(static_cast<std::size_t>(elements));
  if (h5.read_doubles(h, "samples", f.table.data.data(), elements) < 0) corrupt(path, "HDF5: samples unreadable");
  // The block datasets must be the samples' columns, bit for bit (the CRC covers "samples").
  const SampleTable& tab = f.table;
  const struct {
    const char* name;
    int c0, n;
  } blocks[] = {{"time", 0, 1},
                {"positions", tab.colTheta(0), J},
                {"velocities", tab.colRate(0), J},
                {"accelerations", tab.colAccel(0), J},
                {"efforts", tab.colTorque(0), J},
                {"end_a", tab.colEndA(), 2},
                {"base_attitude", tab.colBase(), 1},
                {"base_rate", tab.colBase() + 1, 1}};
  for (const auto& b : blocks) {
    std::uint64_t bd[2] = {0, 0}, n = 0;
    int brank = 0, bfloat = 0;
    // The whole dataset is read: it must hold exactly rows x n values.
    if (h5.dataset_info(h, b.name, &brank, bd, &n, &bfloat) < 0 || bd[0] != dims[0] || n != dims[0] * static_cast<std::uint64_t>(b.n)) {
      corrupt(path, fmt::format("HDF5: dataset {} missing or of the wrong size", b.name));
    }
    std::vector<double> v(static_cast<std::size_t>(n));
    if (h5.read_doubles(h, b.name, v.data(), n) < 0) corrupt(path, fmt::format("HDF5: dataset {} unreadable", b.name));
    for (int r = 0; r < tab.rows(); ++r) {
      for (int c = 0; c < b.n; ++c) {
        if (std::bit_cast<std::uint64_t>(v[static_cast<std::size_t>(r * b.n + c)]) != std::bit_cast<std::uint64_t>(tab.at(r, b.c0 + c))) {
          corrupt(path, fmt::format("HDF5: dataset {} differs from samples at row {}, column {}", b.name, r + 1, b.c0 + c + 1));
        }
      }
    }
  }
  f.full_table = true;
  return f;
}


}  // namespace symdock::export_detail
