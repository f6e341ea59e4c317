/* symdock — the HDF5 module libsymdock_hdf5.so: libhdf5 and its high-level H5LT API behind the
 * table of symdock_hdf5_module.h (docs/architecture.md "The HDF5 module"). */
#include "symdock_hdf5_module.h"

#include <hdf5.h>
#include <hdf5_hl.h>

_Static_assert(sizeof(hid_t) == sizeof(int64_t), "hid_t is int64_t (HDF5 1.10 and later)");

static void quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

static int64_t create(void) {
  quiet();
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  if (fapl < 0) return -1;
  hid_t file = -1;
  if (H5Pset_fapl_core(fapl, 1 << 20, /*backing_store=*/0) >= 0) {
    file = H5Fcreate("symdock_export.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  }
  H5Pclose(fapl);
  return file;
}

static int make_dataset(int64_t file, const char* name, int rank, const uint64_t* dims, const double* data) {
  if (rank < 1 || rank > 2) return -1;
  hsize_t d[2] = {dims[0], rank == 2 ? dims[1] : 1};
  return H5LTmake_dataset_double(file, name, rank, d, data) < 0 ? -1 : 0;
}

static int set_string(int64_t file, const char* object, const char* name, const char* value) {
  return H5LTset_attribute_string(file, object, name, value) < 0 ? -1 : 0;
}

static int set_int(int64_t file, const char* object, const char* name, int value) {
  return H5LTset_attribute_int(file, object, name, &value, 1) < 0 ? -1 : 0;
}

static int set_uint(int64_t file, const char* object, const char* name, unsigned value) {
  return H5LTset_attribute_uint(file, object, name, &value, 1) < 0 ? -1 : 0;
}

static int set_double(int64_t file, const char* object, const char* name, double value) {
  return H5LTset_attribute_double(file, object, name, &value, 1) < 0 ? -1 : 0;
}

static int64_t image(int64_t file, void* buffer, size_t size) {
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) return -1;
  const ssize_t n = H5Fget_file_image(file, buffer, buffer ? size : 0);
  return n < 0 ? -1 : (int64_t)n;
}

static int64_t open_image(const void* data, size_t size) {
  quiet();
  /* Flags 0: the library copies the image and never writes to `data`. */
  return H5LTopen_file_image((void*)data, size, 0);
}

static int string_size(int64_t file, const char* object, const char* name, size_t* size) {
  hsize_t dims[H5S_MAX_RANK];
  H5T_class_t cls;
  size_t tsize = 0;
  if (H5LTget_attribute_info(file, object, name, dims, &cls, &tsize) < 0 || cls != H5T_STRING) return -1;
  *size = tsize;
  return 0;
}

static int get_string(int64_t file, const char* object, const char* name, char* buffer) {
  return H5LTget_attribute_string(file, object, name, buffer) < 0 ? -1 : 0;
}

static int get_uint(int64_t file, const char* object, const char* name, unsigned* value) {
  hsize_t dims[H5S_MAX_RANK];
  H5T_class_t cls;
  size_t tsize = 0;
  int rank = 0;
  /* One value: H5LTget_attribute_uint writes every element of the attribute. */
  if (H5LTget_attribute_ndims(file, object, name, &rank) < 0 || rank > 1) return -1;
  if (H5LTget_attribute_info(file, object, name, dims, &cls, &tsize) < 0 || (rank == 1 && dims[0] != 1)) return -1;
  return H5LTget_attribute_uint(file, object, name, value) < 0 ? -1 : 0;
}

static int dataset_info(int64_t file, const char* name, int* rank, uint64_t dims[2], uint64_t* elements, int* is_float) {
  hsize_t d[H5S_MAX_RANK];
  H5T_class_t cls;
  size_t tsize = 0;
  int r = 0;
  if (H5LTfind_dataset(file, name) <= 0) return -1;
  if (H5LTget_dataset_ndims(file, name, &r) < 0 || r < 0 || r > H5S_MAX_RANK) return -1;
  if (H5LTget_dataset_info(file, name, d, &cls, &tsize) < 0) return -1;
  uint64_t n = 1;
  for (int i = 0; i < r; ++i) n *= d[i];
  *rank = r;
  dims[0] = r >= 1 ? d[0] : 1;
  dims[1] = r >= 2 ? d[1] : 1;
  *elements = n;
  *is_float = cls == H5T_FLOAT;
  return 0;
}

static int read_doubles(int64_t file, const char* name, double* data, uint64_t elements) {
  int rank = 0, is_float = 0;
  uint64_t dims[2], n = 0;
  /* H5LTread_dataset_double writes the whole dataset: refuse one of another size. */
  if (dataset_info(file, name, &rank, dims, &n, &is_float) < 0 || n != elements) return -1;
  return H5LTread_dataset_double(file, name, data) < 0 ? -1 : 0;
}

static void close_file(int64_t file) {
  if (file >= 0) H5Fclose(file);
}

const symdock_hdf5_api* symdock_hdf5_module_api(void) {
  static const symdock_hdf5_api api = {
      SYMDOCK_HDF5_MODULE_ABI, create, make_dataset, set_string, set_int, set_uint, set_double, image,
      open_image, string_size, get_string, get_uint, dataset_info, read_doubles, close_file};
  return &api;
}
