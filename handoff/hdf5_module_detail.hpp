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
/// and never retried). Never throws. It is looked for, in order, in the folder of the object that
/// holds the core (the executable, or the Python extension; symbolic links resolved), the library
/// folder beside it (SYMDOCK_HDF5_MODULE_RELDIR: ../lib/symdock from bin/ as installed and in the
/// build tree), then the run path (DT_RUNPATH, else DT_RPATH, $ORIGIN expanded) of that object:
/// programs built against an installed symdock get the installed module's folder in their run
/// path from symdock::handoff's link options. Never in LD_LIBRARY_PATH nor the system's folders.
const Hdf5Module& hdf5Module();

}  // namespace symdock::export_detail
