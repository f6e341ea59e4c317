#include "handoff/export_format_detail.hpp"

#include "handoff/export_metadata.hpp"
#include "problems/errors.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <bit>
#include <cstring>
#include <vector>

namespace symdock::export_detail {

namespace {

/// An HDF5 id closed by its close function at the end of its scope.
struct H5Handle {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  ~H5Handle() {
    if (id >= 0 && close) close(id);
  }
};

void h5check(herr_t status, const char* what) {
  if (status < 0) throw InternalError(fmt::format("internal error: HDF5: {} failed", what));
}

}  // namespace

std::string renderHdf5(const Json& meta, const SampleTable& tab) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  H5Handle fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  h5check(H5Pset_fapl_core(fapl.id, 1 << 20, /*backing_store=*/0), "H5Pset_fapl_core");
  H5Handle file{H5Fcreate("symdock_export.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id), H5Fclose};
  h5check(static_cast<herr_t>(file.id), "H5Fcreate (in memory)");
  const hid_t f = file.id;
  const auto rows = static_cast<hsize_t>(tab.rows());
  auto dataset = [&](const char* name, int c0, int ncols, const std::string& unit, const std::string& cols) {
    std::vector<double> v;
    for (int r = 0; r < tab.rows(); ++r) {
      for (int c = c0; c < c0 + ncols; ++c) v.push_back(tab.at(r, c));
    }
    const hsize_t dims[2] = {rows, static_cast<hsize_t>(ncols)};
    h5check(H5LTmake_dataset_double(f, name, ncols == 1 ? 1 : 2, dims, v.data()), name);
    h5check(H5LTset_attribute_string(f, name, "units", unit.c_str()), "units attribute");
    h5check(H5LTset_attribute_string(f, name, "columns", cols.c_str()), "columns attribute");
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
  h5check(H5LTset_attribute_string(f, "/", "schema", kExportSchema), "schema attribute");
  const int version = kExportVersion;
  h5check(H5LTset_attribute_int(f, "/", "schema_version", &version, 1), "schema_version attribute");
  const unsigned int crc = tab.crc();
  h5check(H5LTset_attribute_uint(f, "/", "crc32", &crc, 1), "crc32 attribute");
  const double period = meta["sample_period"].get<double>(), duration = meta["duration"].get<double>();
  h5check(H5LTset_attribute_double(f, "/", "sample_period", &period, 1), "sample_period attribute");
  h5check(H5LTset_attribute_double(f, "/", "duration", &duration, 1), "duration attribute");
  const int count = tab.rows();
  h5check(H5LTset_attribute_int(f, "/", "sample_count", &count, 1), "sample_count attribute");
  h5check(H5LTset_attribute_int(f, "/", "joint_count", &J, 1), "joint_count attribute");
  // The most used metadata fields as plain attributes too (h5dump -A shows them); "metadata" has all.
  const std::pair<const char*, std::string> strings[] = {
      {"problem", meta["problem"]["name"].get<std::string>()},   {"problem_sha256", meta["problem"]["sha256"].get<std::string>()},
      {"objective", meta["objective"].get<std::string>()},       {"planner", meta["planner"].get<std::string>()},
      {"created", meta["created"].get<std::string>()},           {"epoch", meta["epoch"].get<std::string>()},
      {"symdock_version", meta["symdock_version"].get<std::string>()}};
  for (const auto& [key, value] : strings) h5check(H5LTset_attribute_string(f, "/", key, value.c_str()), key);
  const double scale = meta["time_scale"].get<double>();
  h5check(H5LTset_attribute_double(f, "/", "time_scale", &scale, 1), "time_scale attribute");
  h5check(H5LTset_attribute_string(f, "/", "metadata", meta.dump().c_str()), "metadata attribute");
  h5check(H5Fflush(f, H5F_SCOPE_GLOBAL), "H5Fflush");
  const ssize_t size = H5Fget_file_image(f, nullptr, 0);
  if (size <= 0) throw InternalError("internal error: HDF5: H5Fget_file_image failed");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(f, bytes.data(), bytes.size()) != size) throw InternalError("internal error: HDF5: H5Fget_file_image failed");
  return bytes;
}

ExportFile readHdf5(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "hdf5";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::string image = bytes;  // H5LTopen_file_image copies it (flags 0)
  H5Handle file{H5LTopen_file_image(image.data(), image.size(), 0), H5Fclose};
  if (file.id < 0) corrupt(path, "HDF5: the file image cannot be opened");
  const hid_t h = file.id;
  hsize_t dims[2] = {0, 0};
  H5T_class_t cls;
  size_t tsize = 0;
  int rank = 0;
  if (H5LTget_attribute_info(h, "/", "metadata", dims, &cls, &tsize) < 0 || cls != H5T_STRING) {
    corrupt(path, "HDF5: no metadata attribute");
  }
  std::string meta(tsize + 1, '\0');
  if (H5LTget_attribute_string(h, "/", "metadata", meta.data()) < 0) corrupt(path, "HDF5: metadata attribute unreadable");
  meta.resize(std::strlen(meta.c_str()));
  f.meta = parseMetaJson(path, meta);
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  unsigned int crc = 0;
  if (H5LTget_attribute_uint(h, "/", "crc32", &crc) < 0) corrupt(path, "HDF5: no crc32 attribute");
  if (crcHex(crc) != metaString(f.meta, "crc32")) {
    corrupt(path, fmt::format("HDF5: crc32 attribute {} != metadata crc32 {}", crcHex(crc), metaString(f.meta, "crc32")));
  }
  if (H5LTget_dataset_ndims(h, "samples", &rank) < 0 || rank != 2 ||
      H5LTget_dataset_info(h, "samples", dims, &cls, &tsize) < 0 || cls != H5T_FLOAT) {
    corrupt(path, "HDF5: no 2-D float dataset \"samples\"");
  }
  if (static_cast<int>(dims[1]) != f.table.cols()) corrupt(path, fmt::format("HDF5: samples has {} columns, expected {}", dims[1], f.table.cols()));
  f.table.data.resize(static_cast<std::size_t>(dims[0] * dims[1]));
  if (H5LTread_dataset_double(h, "samples", f.table.data.data()) < 0) corrupt(path, "HDF5: samples unreadable");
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
    hsize_t bd[2] = {0, 0};
    if (H5LTget_dataset_info(h, b.name, bd, &cls, &tsize) < 0 || bd[0] != dims[0]) corrupt(path, fmt::format("HDF5: dataset {} missing or of the wrong size", b.name));
    std::vector<double> v(static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(b.n));
    if (H5LTread_dataset_double(h, b.name, v.data()) < 0) corrupt(path, fmt::format("HDF5: dataset {} unreadable", b.name));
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
