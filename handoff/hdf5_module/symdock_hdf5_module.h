/* symdock — the interface between the core and the HDF5 module libsymdock_hdf5.so
 * (docs/architecture.md "The HDF5 module"). The module is the only code that links libhdf5: the
 * in-memory file image and the handful of H5LT calls the hdf5 export format needs. The format
 * itself (which datasets and attributes, their checks and error messages) stays in the core,
 * handoff/export_format_hdf5.cpp, which loads the module with dlopen on first use
 * (handoff/hdf5_module.cpp).
 *
 * Plain C, so that the module needs no C++ runtime and no symbol of the core: the core finds one
 * function, symdock_hdf5_module_api(), and calls through the table it returns. File ids are
 * HDF5's hid_t (int64_t). Every function returns < 0 on failure and never prints. */
#ifndef SYMDOCK_HDF5_MODULE_H
#define SYMDOCK_HDF5_MODULE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** The table's layout version: the core refuses a module with another one. */
#define SYMDOCK_HDF5_MODULE_ABI 1
/** The module's file name, and the name of its one exported function. */
#define SYMDOCK_HDF5_MODULE_FILE "libsymdock_hdf5.so"
#define SYMDOCK_HDF5_MODULE_SYMBOL "symdock_hdf5_module_api"

typedef struct symdock_hdf5_api {
  int abi; /**< SYMDOCK_HDF5_MODULE_ABI */

  /* Writing: a new file in memory (H5Pset_fapl_core, no backing store). */
  int64_t (*create)(void);
  /** A rank-1 or rank-2 float64 dataset at the root (H5LTmake_dataset_double). */
  int (*make_dataset)(int64_t file, const char* name, int rank, const uint64_t* dims, const double* data);
  /** Attributes of `object` ("/" or a dataset's name): H5LTset_attribute_string, _int, _uint, _double. */
  int (*set_string)(int64_t file, const char* object, const char* name, const char* value);
  int (*set_int)(int64_t file, const char* object, const char* name, int value);
  int (*set_uint)(int64_t file, const char* object, const char* name, unsigned value);
  int (*set_double)(int64_t file, const char* object, const char* name, double value);
  /** Flushes the file and copies its image into `buffer` when it holds `size` bytes: the image's
   * size (H5Fget_file_image), < 0 on failure. */
  int64_t (*image)(int64_t file, void* buffer, size_t size);

  /* Reading: a file image (H5LTopen_file_image, copied). */
  int64_t (*open_image)(const void* image, size_t size);
  /** The size in bytes of a string attribute's type (its NUL included when it has one); < 0 when
   * the attribute is absent or not a string. */
  int (*string_size)(int64_t file, const char* object, const char* name, size_t* size);
  /** A string attribute into `buffer`, which holds string_size + 1 bytes (NUL-terminated). */
  int (*get_string)(int64_t file, const char* object, const char* name, char* buffer);
  int (*get_uint)(int64_t file, const char* object, const char* name, unsigned* value);
  /** A dataset's rank, its first two dimensions (the second 1 for rank 1), its element count and
   * whether its type is floating point; < 0 when there is no such dataset. */
  int (*dataset_info)(int64_t file, const char* name, int* rank, uint64_t dims[2], uint64_t* elements, int* is_float);
  /** A dataset's elements as float64, into `data` of `elements` values (dataset_info's count). */
  int (*read_doubles)(int64_t file, const char* name, double* data, uint64_t elements);

  /** Closes a file of create or open_image. */
  void (*close)(int64_t file);
} symdock_hdf5_api;

/** The module's one exported function: its table (static storage, never NULL). The module is
 * built with hidden visibility; this is its only dynamic symbol. */
__attribute__((visibility("default"))) const symdock_hdf5_api* symdock_hdf5_module_api(void);

#ifdef __cplusplus
}
#endif

#endif /* SYMDOCK_HDF5_MODULE_H */
