// symdock — the HDF5 module libsymdock_hdf5.so, loaded on first use of the hdf5 export format
// (docs/architecture.md "The HDF5 module"). Only handoff/export_format_hdf5.cpp uses it; nothing
// else in symdock links or loads libhdf5, so the other commands and formats start without it.
#pragma once

#include "handoff/hdf5_module/symdock_hdf5_module.h"

#include <string>
#include <vector>

namespace symdock::export_detail {

/// The module as loaded: its table, or why it could not be loaded.
struct Hdf5Module {
  const symdock_hdf5_api* api = nullptr;  ///< null when it could not be loaded
  std::string path;                       ///< the file loaded, or the one that failed
  /// When api is null: one line naming the module's path and dlerror() (or the table's ABI
  /// mismatch), and the folders searched.
  std::string error;
};

/// The module, loaded once per process on the first call (thread-safe; a failure is kept too,
/// and never retried). Never throws. Where it is looked for: module_detail::moduleFolders()
/// (planner/module_loader_detail.hpp), as every run-time module of symdock.
const Hdf5Module& hdf5Module();

}  // namespace symdock::export_detail
